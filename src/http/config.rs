//! One configuration struct, from flags and `AOSD_*` environment variables.

use std::net::SocketAddr;
use std::path::PathBuf;

/// Log line format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Default)]
pub enum LogFormat {
    /// Human-readable lines.
    #[default]
    Text,
    /// One JSON object per line (for log collectors).
    Json,
}

/// Service settings. Every flag also reads `AOSD_<NAME>` from the environment.
#[derive(Debug, Clone, clap::Args)]
pub struct Config {
    /// Address to serve on (port 0 picks a free port; the bound address is logged).
    #[arg(
        long,
        env = "AOSD_ADDR",
        default_value = "127.0.0.1:8080",
        global = true
    )]
    pub addr: SocketAddr,
    /// Log format.
    #[arg(long, env = "AOSD_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text, global = true)]
    pub log_format: LogFormat,
    /// Largest request body, bytes.
    #[arg(long, env = "AOSD_MAX_BODY_BYTES", default_value_t = 1 << 20, global = true)]
    pub max_body_bytes: usize,
    /// Whole-request timeout, seconds (answered with 503 and Retry-After).
    #[arg(
        long,
        env = "AOSD_REQUEST_TIMEOUT_SECS",
        default_value_t = 30,
        global = true
    )]
    pub request_timeout_secs: u64,
    /// Compute threads: computations run at once (default: the number of cores).
    #[arg(long, env = "AOSD_COMPUTE_CONCURRENCY", global = true)]
    pub compute_concurrency: Option<usize>,
    /// Async runtime threads, which accept, parse, route and write (default: a quarter
    /// of the cores, at least one). Computations run on the compute threads instead.
    #[arg(long, env = "AOSD_IO_THREADS", global = true)]
    pub io_threads: Option<usize>,
    /// Computations allowed to wait for a slot; past it, 503 with Retry-After.
    #[arg(long, env = "AOSD_MAX_QUEUE", default_value_t = 128, global = true)]
    pub max_queue: usize,
    /// Replies kept for repeated identical requests (0 turns the cache off).
    #[arg(long, env = "AOSD_REPLY_CACHE", default_value_t = 256, global = true)]
    pub reply_cache: usize,
    /// Origins allowed by CORS, comma-separated; CORS is off when empty.
    #[arg(long, env = "AOSD_CORS_ORIGINS", value_delimiter = ',', global = true)]
    pub cors_origins: Vec<String>,
    /// Bearer token required on /v1/* (off when neither this nor the file is set).
    #[arg(long, env = "AOSD_AUTH_TOKEN", hide_env_values = true, global = true)]
    pub auth_token: Option<String>,
    /// File holding the bearer token (first line).
    #[arg(long, env = "AOSD_AUTH_TOKEN_FILE", global = true)]
    pub auth_token_file: Option<PathBuf>,
    /// Also require the token on /metrics (health endpoints stay open).
    #[arg(
        long,
        env = "AOSD_AUTH_METRICS",
        default_value_t = false,
        global = true
    )]
    pub auth_metrics: bool,
    /// Requests per second allowed per client IP on /v1/* (0 = unlimited).
    #[arg(long, env = "AOSD_RATE_LIMIT", default_value_t = 0, global = true)]
    pub rate_limit: u32,
    /// Burst allowed above the rate per client IP.
    #[arg(long, env = "AOSD_RATE_BURST", default_value_t = 50, global = true)]
    pub rate_burst: u32,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            addr: SocketAddr::from(([127, 0, 0, 1], 8080)),
            log_format: LogFormat::Text,
            max_body_bytes: 1 << 20,
            request_timeout_secs: 30,
            compute_concurrency: None,
            io_threads: None,
            max_queue: 128,
            reply_cache: 256,
            cors_origins: Vec::new(),
            auth_token: None,
            auth_token_file: None,
            auth_metrics: false,
            rate_limit: 0,
            rate_burst: 50,
        }
    }
}

impl Config {
    /// Slots for concurrent computations.
    pub fn concurrency(&self) -> usize {
        self.compute_concurrency
            .unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(2)
            })
            .max(1)
    }

    /// Threads of the async runtime. A request's I/O costs a small fraction of its
    /// solve, and every further I/O thread competes with the compute threads for the
    /// cores: on 2 cores one thread gave more solved requests/s than two in 27 of 35
    /// alternating load runs (medians from equal to 12 % higher).
    pub fn io_threads(&self) -> usize {
        self.io_threads
            .unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get() / 4)
                    .unwrap_or(1)
            })
            .max(1)
    }

    /// The bearer token, from the flag or the file.
    pub fn token(&self) -> std::io::Result<Option<String>> {
        if let Some(t) = &self.auth_token {
            return Ok(Some(t.trim().to_string()).filter(|t| !t.is_empty()));
        }
        match &self.auth_token_file {
            Some(path) => {
                let text = std::fs::read_to_string(path)?;
                Ok(text
                    .lines()
                    .next()
                    .map(|l| l.trim().to_string())
                    .filter(|t| !t.is_empty()))
            }
            None => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn io_threads_default_to_a_quarter_of_the_cores_and_never_to_none() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(Config::default().io_threads(), (cores / 4).max(1));
        for (asked, got) in [(Some(0), 1), (Some(1), 1), (Some(3), 3)] {
            let config = Config {
                io_threads: asked,
                ..Default::default()
            };
            assert_eq!(config.io_threads(), got);
        }
    }
}
