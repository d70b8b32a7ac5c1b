//! Each worker's thread of its own for the CPU work of its jobs, run at a lower
//! scheduling priority than the threads that serve requests and write the database.
//!
//! A simulation or fit can keep a core busy for seconds. At equal priority the scheduler
//! lets a request thread, or the single database writer, that wakes up wait for such a
//! thread's time slice, and every transaction held meanwhile stalls every other write.
//! [`NICENESS`] steps nicer than the process (on Linux; elsewhere the thread keeps the
//! process's priority), a waking request thread takes the core at once, and the jobs
//! still have every cycle the requests leave.

use std::sync::mpsc;
use tokio::sync::oneshot;

/// How much nicer than the process the computing threads are (niceness runs from -20 to
/// 19, the lowest priority): ten steps give about a tenth of a core's share against a
/// busy thread of the process's own priority.
pub(super) const NICENESS: i32 = 10;

/// The largest niceness there is.
const NICEST: i32 = 19;

type Task = Box<dyn FnOnce() + Send>;

/// A computing thread; it ends once this handle is dropped and its last task is done.
pub(super) struct ComputeThread {
    tasks: mpsc::Sender<Task>,
}

/// Why a task gave no answer.
#[derive(Debug)]
pub(super) enum Gone {
    /// It panicked, saying this; the thread goes on with the next task.
    Panicked(String),
    /// The thread no longer runs.
    Stopped,
}

impl ComputeThread {
    /// Starts the thread, named `name`.
    ///
    /// # Errors
    /// When the operating system refuses a new thread.
    pub(super) fn spawn(name: String) -> std::io::Result<Self> {
        let (tasks, queue) = mpsc::channel::<Task>();
        std::thread::Builder::new().name(name).spawn(move || {
            lower_priority();
            for task in queue {
                task();
            }
        })?;
        Ok(Self { tasks })
    }

    /// Runs `work` on the thread and waits, without blocking the async thread, for what
    /// it returns.
    ///
    /// # Errors
    /// [`Gone`] when `work` panicked or the thread no longer runs.
    pub(super) async fn run<T: Send + 'static>(
        &self,
        work: impl FnOnce() -> T + Send + 'static,
    ) -> Result<T, Gone> {
        let (answer, answered) = oneshot::channel();
        self.tasks
            .send(Box::new(move || {
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
                let _ = answer.send(outcome.map_err(|panic| Gone::Panicked(message_of(&*panic))));
            }))
            .map_err(|_| Gone::Stopped)?;
        answered.await.map_err(|_| Gone::Stopped)?
    }
}

/// What a panic said, when it said it as text.
fn message_of(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// Makes the calling thread [`NICENESS`] steps nicer than it is (at most [`NICEST`]); a
/// refusal is logged, not fatal.
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
fn lower_priority() {
    // SAFETY: getpriority and setpriority read only their integer arguments; `who` 0
    // with PRIO_PROCESS names the calling thread on Linux (niceness is per thread there).
    // A thread started by this process has its niceness, so getpriority's only failure
    // mode, a `who` that names no one, cannot occur.
    let failed = unsafe {
        let current = libc::getpriority(libc::PRIO_PROCESS, 0);
        libc::setpriority(libc::PRIO_PROCESS, 0, (current + NICENESS).min(NICEST))
    } != 0;
    if failed {
        let error = std::io::Error::last_os_error();
        tracing::warn!(%error, "the computing thread keeps the default priority");
    }
}

#[cfg(not(target_os = "linux"))]
fn lower_priority() {}

#[cfg(test)]
mod tests {
    use super::*;

    /// Field `n` (1-based, as `proc(5)` counts) of the calling thread's `stat`.
    #[cfg(target_os = "linux")]
    fn own_stat_field(n: usize) -> i64 {
        let stat = std::fs::read_to_string("/proc/thread-self/stat").expect("stat");
        // The command name, field 2, is in parentheses and may hold spaces.
        let after_name = &stat[stat.rfind(')').expect("name") + 2..];
        after_name
            .split(' ')
            .nth(n - 3)
            .expect("field")
            .parse()
            .expect("number")
    }

    #[cfg(target_os = "linux")]
    #[tokio::test]
    async fn work_runs_on_a_nicer_thread_of_its_name_and_answers() {
        let thread = ComputeThread::spawn("test-compute".into()).expect("thread");
        let here = own_stat_field(19);
        let (nice, name) = thread
            .run(|| {
                let name = std::thread::current().name().map(str::to_string);
                (own_stat_field(19), name)
            })
            .await
            .expect("answer");
        let want = (here + i64::from(NICENESS)).min(i64::from(NICEST));
        assert_eq!(
            nice, want,
            "the computing thread's niceness (the caller's is {here})"
        );
        assert_eq!(
            own_stat_field(19),
            here,
            "the caller's niceness is left alone"
        );
        assert_eq!(name.as_deref(), Some("test-compute"));
    }

    #[tokio::test]
    async fn a_panicking_task_answers_with_its_message_and_the_thread_goes_on() {
        let thread = ComputeThread::spawn("test-panic".into()).expect("thread");
        let panicked = thread.run(|| -> u32 { panic!("a task that fails") }).await;
        assert!(
            matches!(&panicked, Err(Gone::Panicked(m)) if m == "a task that fails"),
            "{panicked:?}"
        );
        assert_eq!(thread.run(|| 6 * 7).await.expect("answer"), 42);
    }
}
