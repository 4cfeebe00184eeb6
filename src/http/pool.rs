//! The compute pool: a fixed set of threads that take CPU work from one FIFO queue.
//!
//! Why not `spawn_blocking` behind a semaphore: there a finished computation frees its
//! slot through the async runtime (the semaphore wakes a waiting task, which then
//! spawns the next job), two cross-thread wakeups during which a core can sit idle.
//! Under the loopback load test that left 15 % of the CPU idle with every slot's
//! request waiting. Here the thread that finishes a job takes the next one itself, and
//! a submission wakes a thread only when one sleeps.

use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};

/// One unit of CPU work; it reports its own result (and catches its own panics).
pub type Job = Box<dyn FnOnce() + Send + 'static>;

/// A fixed number of compute threads and a bounded queue in front of them.
pub struct ComputePool {
    shared: Arc<Shared>,
    threads: usize,
}

struct Shared {
    queue: Mutex<Queue>,
    ready: Condvar,
}

struct Queue {
    jobs: VecDeque<Job>,
    /// Threads waiting for a job.
    idle: usize,
    /// Most jobs allowed to wait while every thread is busy.
    capacity: usize,
    /// Set when the pool is dropped: threads finish the queue, then exit.
    closed: bool,
}

/// The queue is full: every thread is busy and `capacity` jobs wait already.
#[derive(Debug)]
pub struct Full;

impl ComputePool {
    /// Start `threads` (at least one) compute threads that let up to `capacity` jobs
    /// wait for them.
    pub fn new(threads: usize, capacity: usize) -> Self {
        let threads = threads.max(1);
        let shared = Arc::new(Shared {
            queue: Mutex::new(Queue {
                jobs: VecDeque::with_capacity(capacity.min(1024)),
                idle: 0,
                capacity,
                closed: false,
            }),
            ready: Condvar::new(),
        });
        for i in 0..threads {
            let shared = shared.clone();
            let spawned = std::thread::Builder::new()
                .name(format!("aosd-compute-{i}"))
                .spawn(move || shared.work());
            if let Err(e) = spawned {
                tracing::error!(error = %e, "cannot start a compute thread");
            }
        }
        ComputePool { shared, threads }
    }

    /// Its number of threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Jobs queued and not yet taken by a thread.
    pub fn waiting(&self) -> usize {
        self.shared.lock().jobs.len()
    }

    /// Queue `job`, or refuse it when every thread is busy and the queue is full.
    pub fn submit(&self, job: Job) -> Result<(), Full> {
        let mut q = self.shared.lock();
        // Idle threads take a job each at once; beyond them, jobs wait.
        if q.jobs.len() >= q.idle + q.capacity {
            return Err(Full);
        }
        q.jobs.push_back(job);
        let wake = q.idle > 0;
        drop(q);
        if wake {
            self.shared.ready.notify_one();
        }
        Ok(())
    }
}

impl Drop for ComputePool {
    fn drop(&mut self) {
        self.shared.lock().closed = true;
        self.shared.ready.notify_all();
    }
}

impl Shared {
    /// The queue; a job that panicked cannot have left it inconsistent (jobs run
    /// outside the lock), so a poisoned lock is taken as it is.
    fn lock(&self) -> MutexGuard<'_, Queue> {
        self.queue.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// A compute thread's loop: the next job, or sleep until there is one.
    fn work(&self) {
        loop {
            let job = {
                let mut q = self.lock();
                loop {
                    if let Some(job) = q.jobs.pop_front() {
                        break job;
                    }
                    if q.closed {
                        return;
                    }
                    q.idle += 1;
                    q = self.ready.wait(q).unwrap_or_else(|p| p.into_inner());
                    q.idle -= 1;
                }
            };
            // Jobs catch their own panics; this keeps the thread should one not.
            let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(job));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::mpsc;
    use std::time::Duration;

    #[test]
    fn every_job_runs_once_on_a_pool_thread() {
        let pool = ComputePool::new(2, 1000);
        let done = Arc::new(AtomicUsize::new(0));
        let (tx, rx) = mpsc::channel();
        for _ in 0..500 {
            let done = done.clone();
            let tx = tx.clone();
            pool.submit(Box::new(move || {
                done.fetch_add(1, Ordering::SeqCst);
                let name = std::thread::current().name().map(str::to_string);
                tx.send(name).unwrap();
            }))
            .unwrap();
        }
        for _ in 0..500 {
            let name = rx.recv_timeout(Duration::from_secs(10)).unwrap().unwrap();
            assert!(name.starts_with("aosd-compute-"), "{name}");
        }
        assert_eq!(done.load(Ordering::SeqCst), 500);
    }

    #[test]
    fn a_full_queue_refuses_and_a_panicking_job_keeps_its_thread() {
        let pool = ComputePool::new(1, 2);
        let (release, hold) = mpsc::channel::<()>();
        let (started, running) = mpsc::channel();
        pool.submit(Box::new(move || {
            started.send(()).unwrap();
            hold.recv().unwrap();
            panic!("a job's panic");
        }))
        .unwrap();
        running.recv_timeout(Duration::from_secs(10)).unwrap();
        // The one thread is busy: two jobs may wait, the third is refused.
        let (tx, rx) = mpsc::channel();
        for k in 0..2 {
            let tx = tx.clone();
            pool.submit(Box::new(move || tx.send(k).unwrap())).unwrap();
        }
        assert!(pool.submit(Box::new(|| {})).is_err());
        release.send(()).unwrap();
        // After the panic the same thread runs the queue in order.
        assert_eq!(rx.recv_timeout(Duration::from_secs(10)).unwrap(), 0);
        assert_eq!(rx.recv_timeout(Duration::from_secs(10)).unwrap(), 1);
    }

    #[test]
    fn dropping_the_pool_lets_its_threads_finish_the_queue() {
        let (tx, rx) = mpsc::channel();
        {
            let pool = ComputePool::new(1, 10);
            for k in 0..5 {
                let tx = tx.clone();
                pool.submit(Box::new(move || {
                    std::thread::sleep(Duration::from_millis(2));
                    tx.send(k).unwrap();
                }))
                .unwrap();
            }
        }
        drop(tx);
        let got: Vec<i32> = rx.iter().collect();
        assert_eq!(got, vec![0, 1, 2, 3, 4]);
    }
}
