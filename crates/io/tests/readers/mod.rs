//! The Python interpreters the format tests read files back with.
//!
//! [`plain`] is the `python3` on the PATH. [`with_readers`] is an interpreter that imports VTK's
//! and ASE's readers (the PyPI packages `vtk` and `ase`): the `python3` on the PATH when it has
//! both, otherwise a virtual environment under the build directory
//! (`CARGO_TARGET_TMPDIR/python-readers`, i.e. `target/tmp/python-readers`) into which the two
//! packages are installed with pip the first time a test needs them. Every later test, test
//! binary and `cargo test` of the same target directory reuses it; `cargo clean` removes it.
//!
//! The installation runs once even when several test threads and several test processes ask at
//! the same moment: threads of one process share one answer ([`OnceLock`]), processes take an
//! exclusive lock file (`python-readers.lock`, created with `create_new`) and the others wait
//! for it. The holder refreshes the lock file's modification time every second while it works,
//! so a lock left behind by a process that was killed is recognised by its age ([`STALE`]) and
//! taken over. The environment counts as ready only once a marker file is written after the
//! packages import; an interrupted installation is removed and redone.
//!
//! Where Python, its `venv` module or the network is missing, the error says which, and how to
//! provide it.

use std::fs::{self, File, OpenOptions};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::thread::sleep;
use std::time::{Duration, SystemTime};

/// The packages installed into the environment, as pip names them.
const PACKAGES: [&str; 2] = ["vtk", "ase"];

/// What an interpreter must be able to run to read the files back.
const IMPORT_CHECK: &str = "import vtk, ase, numpy";

/// A lock file whose holder has not refreshed it for this long belongs to a dead process.
const STALE: Duration = Duration::from_secs(60);

/// The Python interpreter on the PATH, checked to run.
pub fn plain() -> Result<&'static Path, &'static str> {
    static PLAIN: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    as_static(PLAIN.get_or_init(find_python))
}

/// An interpreter that imports `vtk` and `ase`, installing them into the build directory's
/// virtual environment first when the `python3` on the PATH lacks them.
pub fn with_readers() -> Result<&'static Path, &'static str> {
    static READERS: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    as_static(READERS.get_or_init(|| {
        let base = find_python()?;
        if imports_readers(&base) {
            return Ok(base);
        }
        provision(
            &base,
            &Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-readers"),
        )
    }))
}

fn as_static(r: &'static Result<PathBuf, String>) -> Result<&'static Path, &'static str> {
    match r {
        Ok(p) => Ok(p.as_path()),
        Err(e) => Err(e.as_str()),
    }
}

/// The name of the Python 3 interpreter on the PATH.
const PYTHON: &str = if cfg!(windows) { "python" } else { "python3" };

fn find_python() -> Result<PathBuf, String> {
    let python = PathBuf::from(PYTHON);
    match Command::new(&python)
        .args(["-c", "import sys; sys.exit(sys.version_info < (3, 8))"])
        .output()
    {
        Ok(o) if o.status.success() => Ok(python),
        Ok(o) => Err(format!(
            "the format tests read the written files back with Python, and `{PYTHON}` on the PATH \
             is not a working Python 3.8 or newer ({}{}): install Python 3 with its venv module \
             (Debian/Ubuntu: `apt-get install python3 python3-venv`; others: \
             https://www.python.org/downloads/) or put such a `{PYTHON}` first on the PATH",
            o.status,
            tail(&String::from_utf8_lossy(&o.stderr), 5)
        )),
        Err(e) => Err(format!(
            "the format tests read the written files back with Python, and there is no \
             `{PYTHON}` on the PATH ({e}): install Python 3 with its venv module \
             (Debian/Ubuntu: `apt-get install python3 python3-venv`; others: \
             https://www.python.org/downloads/) or put a `{PYTHON}` first on the PATH"
        )),
    }
}

fn imports_readers(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", IMPORT_CHECK])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn venv_python(venv: &Path) -> PathBuf {
    if cfg!(windows) {
        venv.join("Scripts").join("python.exe")
    } else {
        venv.join("bin").join("python")
    }
}

/// Marks an environment whose packages were installed and imported.
fn ready_marker(venv: &Path) -> PathBuf {
    venv.join("cellsim-readers-ready")
}

fn ready(venv: &Path) -> bool {
    ready_marker(venv).is_file() && imports_readers(&venv_python(venv))
}

/// Creates the environment at `venv` with `base` and installs the packages into it, unless
/// another process did so first; returns the environment's interpreter.
fn provision(base: &Path, venv: &Path) -> Result<PathBuf, String> {
    if ready(venv) {
        return Ok(venv_python(venv));
    }
    let parent = venv.parent().expect("the environment lives in a directory");
    fs::create_dir_all(parent)
        .map_err(|e| format!("cannot create the directory {}: {e}", parent.display()))?;
    let lock = Lock::acquire(&venv.with_extension("lock"))?;
    if ready(venv) {
        return Ok(venv_python(venv));
    }
    let log_path = venv.with_extension("log");
    note(&format!(
        "the `{PYTHON}` on the PATH lacks VTK's and ASE's readers: installing `{}` with pip into \
         {} (once for this target directory; pip's log: {})",
        PACKAGES.join(" "),
        venv.display(),
        log_path.display()
    ));
    if venv.exists() {
        // Left by an interrupted installation, or no longer importing the packages.
        fs::remove_dir_all(venv).map_err(|e| {
            format!(
                "cannot remove the incomplete environment {}: {e}; remove it by hand",
                venv.display()
            )
        })?;
    }
    let log = File::create(&log_path)
        .map_err(|e| format!("cannot create {}: {e}", log_path.display()))?;

    let mut create = Command::new(base);
    create.arg("-m").arg("venv").arg(venv);
    if !lock.run(&mut create, &log)? {
        return Err(format!(
            "`{PYTHON} -m venv {}` failed: this Python cannot create virtual environments. \
             Install its venv module (Debian/Ubuntu: `apt-get install python3-venv`), or install \
             the readers into it yourself with `{PYTHON} -m pip install {}`, or put a Python that \
             has them first on the PATH. Its output:\n{}",
            venv.display(),
            PACKAGES.join(" "),
            tail(&fs::read_to_string(&log_path).unwrap_or_default(), 20)
        ));
    }

    let python = venv_python(venv);
    let mut install = Command::new(&python);
    install
        .args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "--no-input",
        ])
        .args(PACKAGES);
    if !lock.run(&mut install, &log)? {
        return Err(format!(
            "pip could not install `{packages}` into {venv} (needs network access to PyPI and a \
             Python for which `vtk` has wheels). Without network, install them into the \
             `{PYTHON}` on the PATH (`{PYTHON} -m pip install {packages}`) or put a Python that \
             has them first on the PATH, or point pip at a reachable index or a folder of wheels \
             (`PIP_INDEX_URL=...`, or `PIP_NO_INDEX=1 PIP_FIND_LINKS=DIR`); then run the tests \
             again. The end of pip's log ({log}):\n{tail}",
            packages = PACKAGES.join(" "),
            venv = venv.display(),
            log = log_path.display(),
            tail = tail(&fs::read_to_string(&log_path).unwrap_or_default(), 20)
        ));
    }

    let check = Command::new(&python)
        .args(["-c", IMPORT_CHECK])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !check.status.success() {
        return Err(format!(
            "pip installed `{}` into {} but `{IMPORT_CHECK}` fails there:\n{}",
            PACKAGES.join(" "),
            venv.display(),
            tail(&String::from_utf8_lossy(&check.stderr), 20)
        ));
    }
    fs::write(ready_marker(venv), "vtk and ase installed and imported\n")
        .map_err(|e| format!("cannot write {}: {e}", ready_marker(venv).display()))?;
    drop(lock);
    Ok(python)
}

/// An exclusive lock between processes: a file created with `create_new`, removed on drop.
struct Lock {
    path: PathBuf,
    file: File,
}

impl Lock {
    /// Waits until the lock file can be created, taking over one whose holder died.
    fn acquire(path: &Path) -> Result<Lock, String> {
        let mut told = false;
        loop {
            match OpenOptions::new().write(true).create_new(true).open(path) {
                Ok(mut file) => {
                    // Who holds it, for whoever finds the file; the lock is the file itself.
                    let _ = writeln!(file, "process {}", std::process::id());
                    return Ok(Lock {
                        path: path.to_path_buf(),
                        file,
                    });
                }
                Err(e) if e.kind() == ErrorKind::AlreadyExists => {
                    if age(path) > STALE {
                        take_over(path);
                        continue;
                    }
                    if !told {
                        note(&format!(
                            "waiting for another test process that is installing VTK's and \
                             ASE's readers (lock file {})",
                            path.display()
                        ));
                        told = true;
                    }
                    sleep(Duration::from_millis(200));
                }
                Err(e) => {
                    return Err(format!(
                        "cannot create the lock file {}: {e}; the build directory must be \
                         writable",
                        path.display()
                    ));
                }
            }
        }
    }

    /// Runs `cmd` with its output appended to `log`, refreshing the lock every second; returns
    /// whether it succeeded.
    fn run(&self, cmd: &mut Command, log: &File) -> Result<bool, String> {
        let program = cmd.get_program().to_string_lossy().into_owned();
        let out = log.try_clone().map_err(|e| e.to_string())?;
        let err = log.try_clone().map_err(|e| e.to_string())?;
        let mut child = cmd
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .spawn()
            .map_err(|e| format!("cannot run {program}: {e}"))?;
        loop {
            let _ = self.file.set_modified(SystemTime::now());
            match child.try_wait() {
                Ok(Some(status)) => return Ok(status.success()),
                Ok(None) => sleep(Duration::from_secs(1)),
                Err(e) => return Err(format!("cannot wait for {program}: {e}")),
            }
        }
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// How long ago the file was last modified; zero if it is gone.
fn age(path: &Path) -> Duration {
    fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| SystemTime::now().duration_since(t).ok())
        .unwrap_or(Duration::ZERO)
}

/// Removes a stale lock file, one waiter at a time: the waiter that creates the takeover file
/// checks again that the lock is stale and removes it; the others wait. Taking over takes
/// microseconds, so a takeover file older than [`STALE`] is itself left by a dead process.
fn take_over(lock: &Path) {
    let guard = lock.with_extension("lock.takeover");
    match OpenOptions::new().write(true).create_new(true).open(&guard) {
        Ok(_) => {
            if age(lock) > STALE {
                let _ = fs::remove_file(lock);
            }
            let _ = fs::remove_file(&guard);
        }
        Err(_) => {
            if age(&guard) > STALE {
                let _ = fs::remove_file(&guard);
            }
            sleep(Duration::from_millis(200));
        }
    }
}

/// Writes a line to the terminal even while the test harness captures output: installing
/// takes minutes, and a silent pause would look like a hang.
fn note(msg: &str) {
    let _ = writeln!(std::io::stderr(), "note: {msg}");
}

/// The last `n` lines of `text`.
fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}
