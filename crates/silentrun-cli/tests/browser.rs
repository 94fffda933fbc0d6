//! The replay page in a real browser: `silentrun run --replay` on the default
//! scenario, then Debian's headless Chromium runs the page's self-test
//! (`replay.html#selftest`) and takes a screenshot.
//!
//! Without /usr/bin/chromium the test is skipped with a message, unless
//! `SILENTRUN_REQUIRE_BROWSER=1` (CI), which makes a missing browser a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";
/// A hung browser is killed after this long.
const BROWSER_TIMEOUT: Duration = Duration::from_secs(60);
const MAX_PAGE_BYTES: u64 = 5_000_000;

fn browser_available() -> bool {
    if Path::new(CHROMIUM).is_file() {
        return true;
    }
    assert!(
        std::env::var("SILENTRUN_REQUIRE_BROWSER").as_deref() != Ok("1"),
        "{CHROMIUM} is missing and SILENTRUN_REQUIRE_BROWSER=1 (install it: apt-get install chromium)"
    );
    // Written to the process's stderr directly, not by eprintln!: the test harness captures
    // the print macros of a passing test, and a skip must be seen in `cargo test`'s output.
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "skipped: Chromium not found ({CHROMIUM}; apt-get install chromium; \
         SILENTRUN_REQUIRE_BROWSER=1 turns this skip into a failure)"
    );
    false
}

/// What one headless Chromium invocation printed.
struct BrowserRun {
    stdout: String,
    stderr: String,
}

/// Runs Chromium on `url` with a fresh profile under `work`, killing it (and
/// its process group) after [`BROWSER_TIMEOUT`].
fn chromium(url: &str, extra: &[String], work: &Path, name: &str) -> BrowserRun {
    use std::os::unix::process::CommandExt;
    let profile = work.join(format!("profile-{name}"));
    std::fs::create_dir_all(&profile).unwrap();
    let (out_path, err_path) = (work.join(format!("{name}.stdout")), work.join(format!("{name}.stderr")));
    let mut child = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=5000",
            "--window-size=1280,900",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .process_group(0)
        .spawn()
        .expect("chromium starts");
    let start = Instant::now();
    let status: ExitStatus = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > BROWSER_TIMEOUT {
            // Chromium's helpers share its process group: end them all.
            let _ = Command::new("kill").args(["-KILL", "--", &format!("-{}", child.id())]).status();
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium ({name}) did not finish in {BROWSER_TIMEOUT:?}; its stderr is in {}", err_path.display());
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let run = BrowserRun {
        stdout: std::fs::read_to_string(&out_path).unwrap_or_default(),
        stderr: std::fs::read_to_string(&err_path).unwrap_or_default(),
    };
    assert!(status.success(), "chromium ({name}) failed: {status}\n{}", run.stderr);
    run
}

/// Lines of Chromium's log that report the page's console (every level is
/// logged as `INFO:CONSOLE:line]`, and the page itself never logs), a CSP
/// violation or an uncaught exception.
fn console_problems(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| {
            l.contains(":CONSOLE")
                || l.contains("Content Security Policy")
                || l.contains("Uncaught")
                || l.contains("Refused to")
        })
        .collect()
}

/// The JSON the self-test wrote into `<pre id="selftest-result">` of the dumped DOM.
fn selftest_result(dom: &str) -> serde_json::Value {
    let open = dom
        .find(r#"<pre id="selftest-result">"#)
        .unwrap_or_else(|| panic!("no visible self-test result:\n{dom:.2000}"));
    let text = &dom[open..];
    let text = &text[text.find('>').unwrap() + 1..text.find("</pre>").unwrap()];
    let text = text.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&amp;", "&");
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("self-test result is not JSON ({e}): {text}"))
}

fn file_url(path: &Path, fragment: &str) -> String {
    format!("file://{}#{fragment}", path.canonicalize().unwrap().display())
}

fn selftest(page: &Path, work: &Path, name: &str) -> (serde_json::Value, BrowserRun) {
    let run = chromium(&file_url(page, "selftest"), &["--dump-dom".to_string()], work, name);
    (selftest_result(&run.stdout), run)
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 24 && bytes.starts_with(b"\x89PNG\r\n\x1a\n") && &bytes[12..16] == b"IHDR", "not a PNG");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn replay_page_plays_in_chromium_without_requests_or_errors() {
    if !browser_available() {
        return;
    }
    let started = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let cli = Command::new(env!("CARGO_BIN_EXE_silentrun"))
        .env("SILENTRUN_CACHE_DIR", concat!(env!("CARGO_TARGET_TMPDIR"), "/silentrun-cache"))
        .args(["run", "--replay", "--out", out.to_str().unwrap()])
        .output()
        .expect("the binary runs");
    let stdout = String::from_utf8_lossy(&cli.stdout);
    assert!(cli.status.success(), "silentrun run --replay failed:\n{}", String::from_utf8_lossy(&cli.stderr));
    assert!(stdout.contains("replay.html:"), "{stdout}");
    let page = out.join("replay.html");
    let size = std::fs::metadata(&page).unwrap().len();
    assert!(size < MAX_PAGE_BYTES, "replay.html is {size} bytes");

    let keep = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("browser");
    std::fs::create_dir_all(&keep).unwrap();
    std::fs::copy(&page, keep.join("replay.html")).unwrap();

    // The self-test: frame 0 drawn, the slider moved, the picture changed, nothing requested.
    let (r, run) = selftest(&page, dir.path(), "selftest");
    let problems = console_problems(&run.stderr);
    assert!(problems.is_empty(), "console messages, CSP violations or exceptions:\n{}", problems.join("\n"));
    assert_eq!(r["ok"], true, "{r}");
    assert!(r.get("error").is_none(), "{r}");
    assert_eq!(r["resources"], 0, "the page made requests: {r}");
    assert_eq!(r["page_errors"], serde_json::json!([]), "{r}");
    let (pixels, drawn) = (r["pixels"].as_f64().unwrap(), r["non_background"].as_f64().unwrap());
    assert!(pixels > 10_000.0 && drawn > 0.25 * pixels, "too little drawn: {r}");
    assert_eq!(r["frame_changed"], true, "{r}");
    assert!(r["changed_pixels"].as_f64().unwrap() > 1000.0, "{r}");
    assert!(r["slider_frame"].as_u64().unwrap() > 0 && r["shown_t"].as_f64().unwrap() > 0.0, "{r}");
    assert_eq!((r["vehicles"].as_u64(), r["sensors"].as_u64(), r["frames"].as_u64()), (Some(5), Some(12), Some(721)));
    assert!(run.stdout.contains("<title>selftest ok</title>"), "the title reports the verdict");

    // A screenshot 4.5 h into the run, kept for people to look at.
    let png = keep.join("replay.png");
    let _ = std::fs::remove_file(&png);
    let shot = chromium(
        &file_url(&page, "t=16200"),
        &[format!("--screenshot={}", png.display()), "--hide-scrollbars".to_string()],
        dir.path(),
        "screenshot",
    );
    let problems = console_problems(&shot.stderr);
    assert!(problems.is_empty(), "console messages while taking the screenshot:\n{}", problems.join("\n"));
    let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("no screenshot at {}: {e}", png.display()));
    assert_eq!(png_size(&bytes), (1280, 900));
    // A blank 1280 × 900 page compresses to a few kB; the map with its heat map is far larger.
    assert!(bytes.len() > 50_000, "the screenshot is only {} bytes", bytes.len());

    // The checks can fail: a copy of the page that logs an error and asks for a URL is caught.
    let html = std::fs::read_to_string(&page).unwrap();
    let bad = html.replacen(
        "'use strict';",
        "'use strict'; console.error('injected error'); fetch('http://example.com/x').catch(() => {});",
        1,
    );
    assert_ne!(bad, html);
    let bad_page = dir.path().join("bad.html");
    std::fs::write(&bad_page, bad).unwrap();
    let (r, run) = selftest(&bad_page, dir.path(), "control");
    let problems = console_problems(&run.stderr);
    assert!(problems.iter().any(|l| l.contains("injected error")), "console.error not seen:\n{}", run.stderr);
    assert!(problems.iter().any(|l| l.contains("example.com")), "blocked request not seen:\n{}", run.stderr);
    assert_eq!(r["ok"], false, "the page's own check misses the violation: {r}");
    assert!(r["page_errors"].to_string().contains("example.com"), "{r}");

    eprintln!(
        "browser test: replay.html {size} bytes, screenshot {} ({} bytes), {:.1} s in all",
        png.display(),
        bytes.len(),
        started.elapsed().as_secs_f64()
    );
}
