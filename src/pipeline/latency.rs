//! How long a performer's frames take, from arrival to the end of their processing: a fixed-size
//! histogram (`hdrhistogram`, two significant digits: exact below 256 µs, within 0.8% above), so
//! the memory a performer costs does not grow with the length of its stream.

use hdrhistogram::Histogram;

/// The largest latency told apart, in microseconds (an hour); longer ones count as this.
const LONGEST_US: u64 = 3_600_000_000;

/// Latencies of every frame of one performer.
#[derive(Debug, Clone)]
pub struct Latencies {
    histogram: Option<Histogram<u64>>,
    /// The largest noted, exactly (the histogram keeps it to its precision).
    max: u64,
}

impl Default for Latencies {
    fn default() -> Self {
        Latencies {
            // The bounds are constants that hdrhistogram accepts (1 ≤ low, high ≥ 2·low,
            // 2 digits ≤ 5): a failure here would be a bug, and is kept as "no histogram".
            histogram: Histogram::new_with_bounds(1, LONGEST_US, 2).ok(),
            max: 0,
        }
    }
}

impl Latencies {
    /// Notes one frame's latency.
    pub fn note(&mut self, seconds: f64) {
        let us = (seconds * 1e6).clamp(0.0, LONGEST_US as f64) as u64;
        self.max = self.max.max(us);
        if let Some(h) = &mut self.histogram {
            h.saturating_record(us);
        }
    }

    /// p50, p99 and max in microseconds, once a frame has been noted.
    pub fn p50_p99_max(&self) -> Option<[u64; 3]> {
        let h = self.histogram.as_ref().filter(|h| !h.is_empty())?;
        Some([
            h.value_at_quantile(0.5),
            h.value_at_quantile(0.99),
            self.max,
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::Latencies;

    #[test]
    fn quantiles_are_those_of_the_noted_latencies_and_memory_does_not_grow() {
        let mut l = Latencies::default();
        assert_eq!(l.p50_p99_max(), None);
        // 1..=1000 µs once each: p50 500, p99 990 (within the histogram's 0.8%), max 1000.
        for us in 1..=1000u64 {
            l.note(us as f64 * 1e-6);
        }
        let [p50, p99, max] = l.p50_p99_max().unwrap();
        assert!((496..=504).contains(&p50), "p50 {p50}");
        assert!((982..=998).contains(&p99), "p99 {p99}");
        assert_eq!(max, 1000);
        let size = l.histogram.as_ref().unwrap().distinct_values();
        for _ in 0..100_000 {
            l.note(3e-5);
        }
        assert_eq!(l.histogram.as_ref().unwrap().distinct_values(), size);
        // Negative and huge latencies are clamped, never a panic.
        l.note(-1.0);
        l.note(1e9);
        assert_eq!(l.p50_p99_max().unwrap()[2], 3_600_000_000);
    }
}
