//! Config loading: any text gives an engine or training config or a listed error, never a
//! panic; a config that passes its checks has the limits it claims.
#![no_main]

use libfuzzer_sys::fuzz_target;
use motif::config::from_toml;
use motif::engine::config::EngineConfig;
use motif::train::TrainConfig;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(config) = from_toml::<EngineConfig>(text, "fuzz")
        && config.validate("fuzz").is_ok()
    {
        assert!(config.limits.max_performers <= 10_000);
        assert!(config.limits.queue <= 1_000_000);
        assert!(config.limits.max_datagram <= 65_507);
    }
    if let Ok(config) = from_toml::<TrainConfig>(text, "fuzz") {
        let _ = config.validate("fuzz");
    }
});
