//! Output is never lost, and the image never depends on the thread count or the run.
//!
//! A render killed (SIGKILL) or interrupted (SIGINT, Ctrl-C) leaves an earlier file at the
//! output path as it was and no temporary file; an unwritable path, a missing folder or a
//! full disk is a clear error with a non-zero exit status.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use crate::util::{render_cli, scene, tmp};

const EARLIER: &[u8] = b"an earlier image";

/// Starts a render of the showcase that takes many seconds (12 megapixels, one thread).
fn start_long_render(out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_lumen"))
        .args(["render", scene("showcase.ron").to_str().unwrap(), "-o"])
        .arg(out)
        .args([
            "--width",
            "4000",
            "--height",
            "3000",
            "--threads",
            "1",
            "--quiet",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the lumen binary starts")
}

/// Waits a moment, then checks the render is still running: what follows interrupts it
/// mid-render rather than before or after.
fn mid_render(child: &mut Child) {
    std::thread::sleep(Duration::from_millis(300));
    let status = child.try_wait().expect("try_wait");
    assert!(status.is_none(), "the render ended early: {status:?}");
}

/// The names of the files in `dir`.
fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_killed_render_keeps_the_earlier_file_and_leaves_no_temporary() {
    let dir = tmp();
    let out = dir.path().join("showcase.png");
    std::fs::write(&out, EARLIER).unwrap();
    let mut child = start_long_render(&out);
    mid_render(&mut child);
    child.kill().expect("SIGKILL");
    let status = child.wait().unwrap();
    assert!(!status.success());
    assert_eq!(std::fs::read(&out).unwrap(), EARLIER);
    assert_eq!(files_in(dir.path()), ["showcase.png"]);
}

#[test]
fn an_interrupted_render_keeps_the_earlier_file_and_says_so() {
    let dir = tmp();
    let out = dir.path().join("showcase.exr");
    std::fs::write(&out, EARLIER).unwrap();
    let mut child = start_long_render(&out);
    mid_render(&mut child);
    // SIGINT, as Ctrl-C sends it (std has no way to send it but the kill command).
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("the kill command runs");
    assert!(sent.success());
    let result = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&result.stderr);
    // 128 + 2: what a shell reports for a process ended by SIGINT; and a clear message.
    assert_eq!(result.status.code(), Some(130), "{err}");
    assert_eq!(err, "lumen: error: interrupted by SIGINT\n");
    assert_eq!(std::fs::read(&out).unwrap(), EARLIER);
    assert_eq!(files_in(dir.path()), ["showcase.exr"]);
}

/// Renders the small spot scene to `out` and returns (exit code, stderr).
fn render_to(out: &Path, size: &str) -> (Option<i32>, String) {
    let r = render_cli(
        &scene("spot.ron"),
        out,
        &["--width", size, "--height", size, "--quiet"],
    );
    (
        r.status.code(),
        String::from_utf8_lossy(&r.stderr).into_owned(),
    )
}

#[test]
fn unwritable_paths_are_clear_errors() {
    // Tests run as root, so a read-only folder (chmod) would not stop the write. What stops
    // even root: /proc, where no file can be created, and a "folder" that is a file.
    let dir = tmp();
    let file = dir.path().join("a-file");
    std::fs::write(&file, EARLIER).unwrap();
    let cases = [
        (
            Path::new("/proc/lumen-test.png").to_path_buf(),
            "/proc/lumen-test.png: cannot write: ",
        ),
        (file.join("x.png"), "a-file: not a folder"),
        (
            dir.path().join("missing").join("x.png"),
            "missing: the folder does not exist",
        ),
    ];
    for (out, message) in cases {
        let (code, err) = render_to(&out, "8");
        assert_eq!(code, Some(1), "{}: {err}", out.display());
        assert!(err.starts_with("lumen: error: "), "{err}");
        assert!(err.contains(message), "{}: {err}", out.display());
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists());
    }
    assert_eq!(std::fs::read(&file).unwrap(), EARLIER);
    assert_eq!(files_in(dir.path()), ["a-file"]);
}

/// A tmpfs of 64 KiB mounted on a temporary folder, unmounted on drop.
struct TinyDisk(tempfile::TempDir);

impl TinyDisk {
    /// None where mounting is not allowed (not root, or no mount command).
    fn mount() -> Option<TinyDisk> {
        let dir = tmp();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(TinyDisk(dir))
    }
}

impl Drop for TinyDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.0.path()).status();
    }
}

#[test]
fn a_full_disk_is_a_clear_error_and_keeps_the_earlier_file() {
    let Some(disk) = TinyDisk::mount() else {
        eprintln!("skipped: cannot mount a tmpfs here (needs root)");
        return;
    };
    let out = disk.0.path().join("spot.exr");
    std::fs::write(&out, EARLIER).unwrap();
    // 400 x 400 RGB f32 is about 1.9 MB: far more than the 64 KiB the disk holds.
    let (code, err) = render_to(&out, "400");
    assert_eq!(code, Some(1), "{err}");
    assert!(err.starts_with("lumen: error: "), "{err}");
    assert!(
        err.contains("spot.exr: cannot write: No space left on device"),
        "{err}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), EARLIER);
    assert_eq!(files_in(disk.0.path()), ["spot.exr"]);
}

#[test]
fn same_bytes_for_1_2_and_8_threads_and_across_runs() {
    let dir = tmp();
    let s = scene("showcase.ron");
    for ext in ["png", "exr"] {
        let mut images = Vec::new();
        for (run, threads) in ["1", "2", "8", "8", "1"].iter().enumerate() {
            let out = dir.path().join(format!("run{run}.{ext}"));
            let r = render_cli(
                &s,
                &out,
                &[
                    "--threads",
                    threads,
                    "--width",
                    "120",
                    "--height",
                    "90",
                    "--quiet",
                ],
            );
            assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
            images.push((threads, std::fs::read(&out).unwrap()));
        }
        let (_, first) = &images[0];
        assert!(first.len() > 1000, "{ext}: a real image");
        for (threads, bytes) in &images[1..] {
            assert!(
                bytes == first,
                "{ext}: {threads} threads gave other bytes than 1 thread"
            );
        }
    }
}
