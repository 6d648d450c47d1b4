//! Headless Chromium for the tests of the HTML report and the replay: one
//! set of flags and a time limit, so that a browser that hangs fails the
//! test instead of stopping CI (`#[path = "support/browser.rs"] mod browser;`).
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Debian's package `chromium`; `.ci/run` installs it where it can.
pub const CHROMIUM: &str = "/usr/bin/chromium";

/// Flags for a closed network and no GPU (without the background-networking
/// ones Chromium tries Google's hosts at every start).
const FLAGS: [&str; 10] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    // WebGL without a GPU
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
];

/// A browser run longer than this is a hang: the pages are local and their
/// scripts bounded by `--virtual-time-budget`.
const LIMIT: Duration = Duration::from_secs(120);

/// Whether the tests can run: the binary is there. A test that finds it
/// absent prints why it skips and passes.
pub fn available() -> bool {
    if Path::new(CHROMIUM).exists() {
        return true;
    }
    println!("skipped: {CHROMIUM} is not installed (Debian package `chromium`)");
    false
}

/// Chromium on `url` with the common flags, a fresh profile in `profile`,
/// `extra` flags (`--dump-dom`, `--screenshot=…`), and a virtual-time
/// budget of `budget_ms` for the page's scripts; killed after [`LIMIT`].
pub fn run(url: &str, profile: &Path, budget_ms: u32, extra: &[String]) -> Output {
    let mut child = Command::new(CHROMIUM)
        .args(FLAGS)
        .arg(format!("--virtual-time-budget={budget_ms}"))
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    // the pipes are read on threads so that a chatty browser cannot block
    // on a full pipe while we wait for it
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut stdout, &mut v).ok();
        v
    });
    let err = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut stderr, &mut v).ok();
        v
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for chromium") {
            break status;
        }
        if start.elapsed() > LIMIT {
            child.kill().ok();
            child.wait().ok();
            panic!("chromium did not end within {LIMIT:?} on {url}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

/// The DOM the page's script left.
pub fn dump_dom(url: &str, profile: &Path, budget_ms: u32) -> String {
    let out = run(url, profile, budget_ms, &["--dump-dom".to_string()]);
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A screenshot of the page as a PNG at `png`, 640×480 pixels.
pub fn screenshot(url: &str, png: &Path, profile: &Path, budget_ms: u32) {
    let out = run(
        url,
        profile,
        budget_ms,
        &[
            format!("--screenshot={}", png.display()),
            "--window-size=640,480".to_string(),
        ],
    );
    assert!(
        png.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}
