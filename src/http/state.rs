//! Shared state and the one way CPU work runs: on the compute pool's threads, behind a
//! bounded queue, so health checks (on the async runtime) stay fast under load and a
//! burst past the limit gets 503 + Retry-After instead of an unbounded queue.

use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::config::Config;
use super::error::ApiError;
use super::metrics::Metrics;
use super::pool::ComputePool;

/// Everything handlers share.
pub struct AppState {
    /// Settings.
    pub config: Config,
    /// Metrics.
    pub metrics: Metrics,
    /// The threads computations run on.
    pool: ComputePool,
    /// The bearer token, when auth is on.
    pub token: Option<String>,
    /// Per-client rate limiter, when on.
    pub limiter: Option<super::ratelimit::RateLimiter>,
    /// Replies to repeated identical requests.
    pub cache: super::cache::ReplyCache,
}

/// The handle handlers get.
pub type App = Arc<AppState>;

/// Sets the flag when dropped: the handler's future is dropped when the client goes
/// away, and long computations check the flag between units of work.
struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

impl AppState {
    /// State from a configuration.
    pub fn new(config: Config, token: Option<String>) -> App {
        let limiter = (config.rate_limit > 0)
            .then(|| super::ratelimit::RateLimiter::new(config.rate_limit, config.rate_burst));
        Arc::new(AppState {
            pool: ComputePool::new(config.concurrency(), config.max_queue),
            metrics: Metrics::default(),
            token,
            limiter,
            cache: super::cache::ReplyCache::new(config.reply_cache),
            config,
        })
    }

    /// Computations queued for the compute pool and not yet started.
    pub fn waiting(&self) -> usize {
        self.pool.waiting()
    }

    /// Run `work` on the compute pool, or refuse it with 503 when every thread is busy
    /// and the queue is full. `work` gets a flag that turns true if the client
    /// disconnects; a job whose client left while it waited is not started. `kind`
    /// labels the solver-time metric.
    pub async fn compute<T, F>(&self, kind: &'static str, work: F) -> Result<T, ApiError>
    where
        T: Send + 'static,
        F: FnOnce(&AtomicBool) -> T + Send + 'static,
    {
        let cancel = Arc::new(AtomicBool::new(false));
        let _guard = CancelOnDrop(cancel.clone());
        let (tx, rx) = tokio::sync::oneshot::channel();
        let in_flight = self.metrics.in_flight.clone();
        let span = tracing::Span::current();
        let job = Box::new(move || {
            if cancel.load(Ordering::Relaxed) {
                return;
            }
            let reply = {
                // Counted until the work itself ends: a dropped request (client gone,
                // timeout) does not stop work that does not check `cancel`.
                in_flight.fetch_add(1, Ordering::SeqCst);
                let _in_flight = scopeguard(|| {
                    in_flight.fetch_sub(1, Ordering::SeqCst);
                });
                let _enter = span.enter();
                let started = Instant::now();
                let result = std::panic::catch_unwind(AssertUnwindSafe(|| work(&cancel)));
                (result, started.elapsed())
            };
            let _ = tx.send(reply);
        });
        if self.pool.submit(job).is_err() {
            self.metrics.rejected();
            return Err(ApiError::Overloaded(
                format!(
                    "all {} computation slots are busy and {} requests are already waiting",
                    self.pool.threads(),
                    self.config.max_queue
                ),
                1,
            ));
        }
        match rx.await {
            Ok((Ok(value), took)) => {
                self.metrics.solver(kind, took.as_secs_f64());
                Ok(value)
            }
            Ok((Err(_), _)) => {
                tracing::error!(kind, "computation panicked");
                Err(ApiError::Internal)
            }
            // The job was dropped without a reply (it never ran): not while the
            // pool's threads run every queued job.
            Err(_) => Err(ApiError::Internal),
        }
    }
}

/// Run a closure on drop.
fn scopeguard<F: FnMut()>(f: F) -> impl Drop {
    struct Guard<F: FnMut()>(F);
    impl<F: FnMut()> Drop for Guard<F> {
        fn drop(&mut self) {
            (self.0)()
        }
    }
    Guard(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_computation_whose_client_left_while_it_waited_is_not_started() {
        let config = Config {
            compute_concurrency: Some(1),
            ..Default::default()
        };
        let app = AppState::new(config, None);
        let (release, hold) = std::sync::mpsc::channel::<()>();
        let first = {
            let app = app.clone();
            tokio::spawn(async move {
                app.compute("test", move |_| {
                    hold.recv().unwrap();
                    1
                })
                .await
            })
        };
        while app.metrics.in_flight.load(Ordering::SeqCst) == 0 {
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        let ran = Arc::new(AtomicBool::new(false));
        let flag = ran.clone();
        let second = app.compute("test", move |_| flag.store(true, Ordering::SeqCst));
        // The client gives up while the one thread is busy: its future is dropped.
        assert!(
            tokio::time::timeout(Duration::from_millis(20), second)
                .await
                .is_err()
        );
        release.send(()).unwrap();
        assert_eq!(first.await.unwrap().unwrap(), 1);
        // The queue is FIFO: once a later job has run, the abandoned one was taken.
        assert_eq!(app.compute("test", |_| 3).await.unwrap(), 3);
        assert!(!ran.load(Ordering::SeqCst));
        assert_eq!(app.waiting(), 0);
        assert_eq!(app.metrics.in_flight.load(Ordering::SeqCst), 0);
    }

    #[tokio::test]
    async fn a_panicking_computation_is_an_internal_error_and_the_pool_goes_on() {
        let config = Config {
            compute_concurrency: Some(1),
            ..Default::default()
        };
        let app = AppState::new(config, None);
        let failed = app
            .compute("test", |_| -> u8 { panic!("a solver bug") })
            .await;
        assert!(matches!(failed, Err(ApiError::Internal)), "{failed:?}");
        assert_eq!(app.compute("test", |_| 7).await.unwrap(), 7);
        assert_eq!(app.metrics.in_flight.load(Ordering::SeqCst), 0);
    }
}
