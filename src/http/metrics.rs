//! Prometheus metrics, kept by hand (a handful of counters and histograms does not
//! need a metrics framework): requests and latencies by route and status, solver time
//! by endpoint, computations in flight and waiting.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::Mutex;
use std::sync::atomic::{AtomicI64, Ordering};

/// Histogram bucket upper bounds, seconds.
const BUCKETS: [f64; 14] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0,
];

#[derive(Default, Clone)]
struct Histogram {
    counts: [u64; BUCKETS.len()],
    count: u64,
    sum: f64,
}

impl Histogram {
    fn observe(&mut self, v: f64) {
        for (i, b) in BUCKETS.iter().enumerate() {
            if v <= *b {
                self.counts[i] += 1;
            }
        }
        self.count += 1;
        self.sum += v;
    }

    fn render(&self, out: &mut String, name: &str, labels: &str) {
        for (i, b) in BUCKETS.iter().enumerate() {
            let _ = writeln!(
                out,
                "{name}_bucket{{{labels},le=\"{b}\"}} {}",
                self.counts[i]
            );
        }
        let _ = writeln!(out, "{name}_bucket{{{labels},le=\"+Inf\"}} {}", self.count);
        let _ = writeln!(out, "{name}_sum{{{labels}}} {}", self.sum);
        let _ = writeln!(out, "{name}_count{{{labels}}} {}", self.count);
    }
}

/// The service's metrics.
#[derive(Default)]
pub struct Metrics {
    requests: Mutex<BTreeMap<(String, String, u16), u64>>,
    latency: Mutex<BTreeMap<String, Histogram>>,
    solver: Mutex<BTreeMap<String, Histogram>>,
    /// Computations running on the compute pool (shared with the running work, which
    /// decrements it when it ends, also when its client has gone).
    pub in_flight: std::sync::Arc<AtomicI64>,
    rejected: Mutex<u64>,
}

impl Metrics {
    /// Record one finished request.
    pub fn request(&self, route: &str, method: &str, status: u16, seconds: f64) {
        if let Ok(mut m) = self.requests.lock() {
            *m.entry((route.to_string(), method.to_string(), status))
                .or_default() += 1;
        }
        if let Ok(mut m) = self.latency.lock() {
            m.entry(route.to_string()).or_default().observe(seconds);
        }
    }

    /// Record one solver run.
    pub fn solver(&self, kind: &str, seconds: f64) {
        if let Ok(mut m) = self.solver.lock() {
            m.entry(kind.to_string()).or_default().observe(seconds);
        }
    }

    /// Record a computation refused at the concurrency limit.
    pub fn rejected(&self) {
        if let Ok(mut r) = self.rejected.lock() {
            *r += 1;
        }
    }

    /// Prometheus text exposition format 0.0.4; `waiting` is the compute pool's queue.
    pub fn render(&self, waiting: usize) -> String {
        let mut out = String::new();
        out.push_str(
            "# HELP aosd_http_requests_total HTTP requests by route, method and status.\n",
        );
        out.push_str("# TYPE aosd_http_requests_total counter\n");
        if let Ok(m) = self.requests.lock() {
            for ((route, method, status), n) in m.iter() {
                let _ = writeln!(
                    out,
                    "aosd_http_requests_total{{route=\"{}\",method=\"{method}\",status=\"{status}\"}} {n}",
                    escape(route)
                );
            }
        }
        out.push_str("# HELP aosd_http_request_duration_seconds Request latency by route.\n");
        out.push_str("# TYPE aosd_http_request_duration_seconds histogram\n");
        if let Ok(m) = self.latency.lock() {
            for (route, h) in m.iter() {
                h.render(
                    &mut out,
                    "aosd_http_request_duration_seconds",
                    &format!("route=\"{}\"", escape(route)),
                );
            }
        }
        out.push_str("# HELP aosd_solver_duration_seconds Time on the compute pool by computation (the solve, and for profiles the rendering of the reply).\n");
        out.push_str("# TYPE aosd_solver_duration_seconds histogram\n");
        if let Ok(m) = self.solver.lock() {
            for (kind, h) in m.iter() {
                h.render(
                    &mut out,
                    "aosd_solver_duration_seconds",
                    &format!("kind=\"{}\"", escape(kind)),
                );
            }
        }
        out.push_str("# HELP aosd_computations_in_flight Computations running now.\n");
        out.push_str("# TYPE aosd_computations_in_flight gauge\n");
        let _ = writeln!(
            out,
            "aosd_computations_in_flight {}",
            self.in_flight.load(Ordering::Relaxed)
        );
        out.push_str("# HELP aosd_computations_waiting Computations waiting for a slot.\n");
        out.push_str("# TYPE aosd_computations_waiting gauge\n");
        let _ = writeln!(out, "aosd_computations_waiting {waiting}");
        out.push_str(
            "# HELP aosd_computations_rejected_total Computations refused with 503 at the limit.\n",
        );
        out.push_str("# TYPE aosd_computations_rejected_total counter\n");
        let _ = writeln!(
            out,
            "aosd_computations_rejected_total {}",
            self.rejected.lock().map(|r| *r).unwrap_or(0)
        );
        out
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exposition_counts_requests_and_buckets() {
        let m = Metrics::default();
        m.request("/v1/response", "POST", 200, 0.003);
        m.request("/v1/response", "POST", 200, 0.2);
        m.solver("response", 0.001);
        let text = m.render(0);
        assert!(text.contains(
            "aosd_http_requests_total{route=\"/v1/response\",method=\"POST\",status=\"200\"} 2"
        ));
        assert!(text.contains(
            "aosd_http_request_duration_seconds_bucket{route=\"/v1/response\",le=\"0.005\"} 1"
        ));
        assert!(text.contains("aosd_solver_duration_seconds_count{kind=\"response\"} 1"));
    }
}
