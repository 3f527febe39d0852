//! One node process: how it is started, watched, stopped, and what it printed.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use brash_launch::{NodeLaunch, NodePlan};
use brash_runtime::{NodeArgs, Session};

/// A running (or ended) node process. Its output goes to a log file in the run directory.
pub struct NodeProcess {
    name: String,
    child: Child,
    log: PathBuf,
    exit: Option<Result<(), String>>,
    started: std::time::Instant,
    /// CPU time (user + system) and wall time of the process, s, once it has ended.
    times: Option<(f64, f64)>,
    /// Its nice value as the launcher set it (0: the launcher's own priority).
    nice: i32,
}

/// A command that runs this brash executable again — the very file this process was started
/// from, even when it has been replaced or removed since (a `cargo build` or `cargo install`
/// during a long run or study): on Linux through `/proc/self/exe`, which names the running
/// process's own image, with the executable's path as the child's `argv[0]` (so `ps` shows
/// it); elsewhere by its path. A study's runs and a run's nodes are then all one binary.
pub fn own_executable() -> Result<Command, String> {
    let path =
        std::env::current_exe().map_err(|e| format!("cannot find the brash executable: {e}"))?;
    let own_image = Path::new("/proc/self/exe");
    if cfg!(target_os = "linux") && own_image.exists() {
        use std::os::unix::process::CommandExt;
        // current_exe reads that link: "PATH (deleted)" once the file is gone.
        let shown = path.to_string_lossy();
        let shown = shown
            .strip_suffix(" (deleted)")
            .unwrap_or(&shown)
            .to_string();
        let mut c = Command::new(own_image);
        c.arg0(shown);
        Ok(c)
    } else {
        Ok(Command::new(path))
    }
}

/// CPU time (user + system) of every child process reaped so far, s.
fn children_cpu_s() -> f64 {
    // SAFETY: getrusage(2) writes into the struct we pass.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe {
        libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage);
    }
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(usage.ru_utime) + t(usage.ru_stime)
}

impl NodeProcess {
    /// Starts the process of `node`.
    pub fn spawn(
        node: &NodePlan,
        plan: &Path,
        session: &Session,
        run_dir: &Path,
    ) -> Result<NodeProcess, String> {
        let args = NodeArgs {
            plan: plan.to_path_buf(),
            node: node.name.clone(),
            session: session.token().to_string(),
        };
        let mut cmd = match &node.launch {
            NodeLaunch::Builtin(kind) => {
                // Built-in nodes run as `brash node KIND`; BRASH_EXE overrides which executable
                // (for programs that embed the launcher, such as the benchmarks).
                let mut c = match std::env::var_os("BRASH_EXE") {
                    Some(p) => Command::new(p),
                    None => own_executable()?,
                };
                c.arg("node").arg(kind);
                c
            }
            NodeLaunch::Program(path) => Command::new(path),
        };
        let log = run_dir.join(format!("{}.log", node.name));
        let out =
            File::create(&log).map_err(|e| format!("cannot create {}: {e}", log.display()))?;
        let err = out
            .try_clone()
            .map_err(|e| format!("cannot create {}: {e}", log.display()))?;
        // The node must not outlive the launcher (killed, hung up): the kernel sends it SIGTERM
        // when the launcher dies, and it stops as on Ctrl-C. A launcher already gone by the
        // time the child runs is caught by its parent's pid having changed.
        let launcher = std::process::id() as libc::pid_t;
        // SAFETY: only async-signal-safe calls (prctl, getppid, _exit) between fork and exec.
        unsafe {
            use std::os::unix::process::CommandExt;
            cmd.pre_exec(move || {
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                if libc::getppid() != launcher {
                    libc::_exit(1);
                }
                Ok(())
            });
        }
        let child = cmd
            .args(args.to_args())
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .spawn()
            .map_err(|e| format!("cannot start node '{}': {e}", node.name))?;
        Ok(NodeProcess {
            name: node.name.clone(),
            child,
            log,
            exit: None,
            started: std::time::Instant::now(),
            times: None,
            nice: 0,
        })
    }

    /// Lowers the process's CPU priority to nice value `nice` (0 ..= 19; higher yields more):
    /// the kernel then gives it only what processes of the launcher's priority leave. Its
    /// results do not change — scheduling moves no bit of a run. A process that has already
    /// ended is left as it was.
    pub fn set_nice(&mut self, nice: i32) -> Result<(), String> {
        if self.poll().is_some() {
            return Ok(());
        }
        // SAFETY: setpriority reads only its arguments; the pid is this launcher's own child,
        // not yet reaped (`poll` just found it running, and only `poll` reaps it), so it names
        // no other process.
        let r = unsafe { libc::setpriority(libc::PRIO_PROCESS, self.child.id(), nice) };
        if r != 0 {
            return Err(format!(
                "cannot lower the priority of node '{}': {}",
                self.name,
                std::io::Error::last_os_error()
            ));
        }
        self.nice = nice;
        Ok(())
    }

    /// The nice value the launcher gave the process (0 unless [`NodeProcess::set_nice`]).
    pub fn nice(&self) -> i32 {
        self.nice
    }

    /// The node's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// CPU time and wall time of the process, s, once it has ended. The CPU time is the
    /// growth of the launcher's reaped-children total across this child's reaping (children
    /// are reaped one at a time, so it is this child's own).
    pub fn times(&self) -> Option<(f64, f64)> {
        self.times
    }

    /// `None` while running; then `Ok` for a clean exit or `Err(how it ended)`.
    pub fn poll(&mut self) -> Option<Result<(), String>> {
        let before = children_cpu_s();
        if self.exit.is_none()
            && let Ok(Some(status)) = self.child.try_wait()
        {
            self.times = Some((
                children_cpu_s() - before,
                self.started.elapsed().as_secs_f64(),
            ));
            use std::os::unix::process::ExitStatusExt;
            self.exit = Some(if status.success() {
                Ok(())
            } else if let Some(sig) = status.signal() {
                Err(format!("was killed by signal {sig} ({})", signal_name(sig)))
            } else {
                Err(format!("exited with code {}", status.code().unwrap_or(-1)))
            });
        }
        self.exit.clone()
    }

    /// Asks it to stop (SIGTERM; SIGCONT first, so that a stopped process can act on it).
    pub fn terminate(&mut self) {
        if self.poll().is_none() {
            // SAFETY: kill(2) with a pid we own and valid signal numbers.
            unsafe {
                libc::kill(self.child.id() as i32, libc::SIGCONT);
                libc::kill(self.child.id() as i32, libc::SIGTERM);
            }
        }
    }

    /// True while the process is stopped by a signal (SIGSTOP, SIGTSTP): its state in
    /// /proc/PID/stat is `T`. A debugger's stop (`t`, tracing) is not counted, so that a node
    /// can be debugged under its launcher.
    pub fn is_stopped(&self) -> bool {
        std::fs::read_to_string(format!("/proc/{}/stat", self.child.id()))
            .ok()
            .and_then(|s| {
                s.rsplit_once(')')
                    .and_then(|(_, rest)| rest.trim_start().chars().next())
            })
            .is_some_and(|state| state == 'T')
    }

    /// Kills it (SIGKILL) and reaps it.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        self.poll();
    }

    /// The last `n` lines it printed, indented.
    pub fn log_tail(&self, n: usize) -> String {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let lines: Vec<_> = text.lines().filter(|l| !l.trim().is_empty()).collect();
        lines[lines.len().saturating_sub(n)..]
            .iter()
            .map(|l| format!("    {l}"))
            .collect::<Vec<_>>()
            .join("\n")
    }
}

impl Drop for NodeProcess {
    fn drop(&mut self) {
        if self.poll().is_none() {
            self.kill();
        }
    }
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGKILL => "SIGKILL",
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGABRT => "SIGABRT",
        libc::SIGTERM => "SIGTERM",
        libc::SIGINT => "SIGINT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        _ => "signal",
    }
}
