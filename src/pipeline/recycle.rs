//! Buffers for the lists of numbers events carry, reused once every sink has let go of them.
//!
//! An event crosses to the sink thread (and on to WebSocket subscribers) holding an `Arc` of
//! its buffer. The pipeline keeps its own `Arc` of each buffer it has handed out; one that only
//! the pipeline holds again is free, and is refilled in place. So the number of buffers is the
//! number of events in flight, and after warm-up filling one allocates nothing. No crate does
//! this for `Arc<Vec<f64>>` without a lock or a return channel; the whole of it is the scan
//! below.

use std::sync::Arc;

/// A pipeline's buffers.
#[derive(Debug, Default)]
pub struct Buffers {
    slots: Vec<Arc<Vec<f64>>>,
}

impl Buffers {
    /// A shared buffer holding `values`: a free one refilled, or a new one when every buffer
    /// is still held by a sink.
    pub fn fill(&mut self, values: impl IntoIterator<Item = f64>) -> Arc<Vec<f64>> {
        let free = self
            .slots
            .iter_mut()
            .position(|a| Arc::get_mut(a).is_some());
        let slot = match free {
            Some(i) => &mut self.slots[i],
            None => {
                self.slots.push(Arc::new(Vec::new()));
                let last = self.slots.len() - 1;
                &mut self.slots[last]
            }
        };
        if let Some(v) = Arc::get_mut(slot) {
            v.clear();
            v.extend(values);
        }
        slot.clone()
    }

    /// How many buffers there are (free or held).
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether none was ever handed out.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_buffer_is_reused_once_its_holders_let_go_and_never_while_held() {
        let mut buffers = Buffers::default();
        let a = buffers.fill([1.0, 2.0]);
        let b = buffers.fill([3.0]);
        assert_eq!((a.as_slice(), b.as_slice()), (&[1.0, 2.0][..], &[3.0][..]));
        assert_eq!(buffers.len(), 2, "a held buffer is not refilled");
        drop(a);
        let c = buffers.fill([4.0, 5.0, 6.0]);
        assert_eq!(*c, vec![4.0, 5.0, 6.0]);
        assert_eq!(*b, vec![3.0], "the held one is untouched");
        assert_eq!(buffers.len(), 2, "the freed one was reused");
    }
}
