#!/usr/bin/env python3
"""quiet_logs.py: sdgc's standard output carries data only, and its
standard error tells a terminal and a log how the run goes and ends.

Each check runs the real program on the office example at 32x32 with one
subframe, its streams redirected as a user's shell, a Slurm job or a pipe
into jq would:
  - standard output is empty by default, into a file and into a pipe;
  - with --manifest-stdout it holds exactly the manifest's bytes, and jq
    reads every line of it while the progress goes to a terminal as whole
    lines, never a redrawn one between them;
  - in a log (standard error a file), --progress-every N gives a line
    every N frames that parses as "sdgc: D/T frames (P%), R frames/s,
    E elapsed, L left", and 0 gives none;
  - on a terminal (a pseudo-terminal from the pty module), the line is
    redrawn in place with \\r and ends with 100%;
  - a run stopped by SIGINT or SIGTERM says so in its summary and gives
    the command that resumes it; that command, run as printed, completes
    the folder into the very bytes of an uninterrupted run.
A run is stopped mid-way without timing anything: its manifest lines go
into a pipe of one page that the test reads slowly, which holds the
writers, and so the renderer, a few frames behind what the test read."""
import fcntl
import filecmp
import os
import pty
import re
import shutil
import signal
import subprocess
import sys
import tempfile

SDGC = os.environ.get("SDGC")
ROOT = os.environ.get("SDGC_SOURCE_ROOT")
SCENE = os.path.join(ROOT or ".", "examples/office/scene.yaml")
SMALL = ["--set", "render.resolution=[32, 32]", "--set", "render.subframes=1", "-j", "2"]
LINE = re.compile(r"^sdgc: (\d+)/(\d+) frames? \((\d+)%\), (\d+\.\d\d) frames/s, "
                  r"(\d+:\d\d(?::\d\d)?) elapsed, (\d+:\d\d(?::\d\d)?|\?) left$")
FRAMES = 60


def sdgc(args, **kwargs):
    return subprocess.run([SDGC, SCENE, *SMALL, *args], **kwargs)


def progress_lines(text):
    return [m for m in (LINE.match(line) for line in text.splitlines()) if m]


def stdout_is_empty_by_default(work):
    with open(os.path.join(work, "out.txt"), "wb") as out:
        to_file = sdgc(["-n", "3", "-o", os.path.join(work, "file")], stdout=out,
                       stderr=subprocess.DEVNULL)
    assert to_file.returncode == 0, to_file.returncode
    assert os.path.getsize(os.path.join(work, "out.txt")) == 0, "stdout into a file is not empty"
    to_pipe = sdgc(["-n", "3", "-o", os.path.join(work, "pipe")], capture_output=True)
    assert to_pipe.returncode == 0, to_pipe.stderr
    assert to_pipe.stdout == b"", f"stdout into a pipe: {to_pipe.stdout[:200]!r}"


def manifest_stdout_prints_exactly_the_manifest_lines(work):
    folder = os.path.join(work, "echo")
    r = sdgc(["-n", "5", "-o", folder, "--manifest-stdout"], capture_output=True)
    assert r.returncode == 0, r.stderr
    with open(os.path.join(folder, "frames.jsonl"), "rb") as f:
        manifest = f.read()
    assert manifest.count(b"\n") == 5
    assert r.stdout == manifest, "stdout is not the manifest, byte for byte"


def manifest_stdout_refuses_the_tar_stream(work):
    r = sdgc(["-n", "1", "-o", "-", "--manifest-stdout"], capture_output=True)
    assert r.returncode == 2 and r.stdout == b"", (r.returncode, r.stdout[:100])
    assert b"--manifest-stdout and -o - exclude each other" in r.stderr, r.stderr


def log_progress_lines_come_every_n_frames_and_parse(work):
    r = sdgc(["-n", "20", "-o", os.path.join(work, "log"), "--progress-every", "5"], capture_output=True,
             text=True)
    assert r.returncode == 0, r.stderr
    assert "\r" not in r.stderr, "a log got a redrawn line"
    lines = progress_lines(r.stderr)
    assert [(int(m[1]), int(m[2]), int(m[3])) for m in lines] == \
        [(5, 20, 25), (10, 20, 50), (15, 20, 75), (20, 20, 100)], r.stderr
    assert all(float(m[4]) > 0 for m in lines), r.stderr
    assert lines[-1][6] == "0:00", "nothing is left after the last frame"
    summary = r.stderr.splitlines()[-1]
    assert summary.startswith(f"sdgc: complete, 20 of 20 frames in {work}/log: 20 written in "), summary
    none = sdgc(["-n", "6", "-o", os.path.join(work, "none"), "--progress-every", "0"], capture_output=True,
                text=True)
    assert none.returncode == 0 and not progress_lines(none.stderr), none.stderr
    bad = sdgc(["-n", "1", "--progress-every", "5m"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--progress-every expects" in bad.stderr, bad.stderr


def read_all(fd):
    """Everything a pseudo-terminal's master reads until the child closes it."""
    data = b""
    while True:
        try:
            chunk = os.read(fd, 65536)
        except OSError:  # EIO: the other side is closed
            return data
        if not chunk:
            return data
        data += chunk


def on_terminal(args, stdout):
    """Run sdgc with standard error on a pseudo-terminal; its exit status
    and what the terminal showed."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([SDGC, SCENE, *SMALL, *args], stdout=stdout, stderr=slave)
    os.close(slave)
    shown = read_all(master).decode()
    os.close(master)
    return proc.wait(), shown


def terminal_progress_is_redrawn_in_place_up_to_100_percent(work):
    with open(os.path.join(work, "tty.out"), "wb") as out:
        status, shown = on_terminal(["-n", "12", "-o", os.path.join(work, "tty")], out)
    assert status == 0, shown
    assert os.path.getsize(os.path.join(work, "tty.out")) == 0, "stdout is not empty"
    redraws = [part.replace("\x1b[K", "").strip() for part in shown.split("\r")[1:]]
    lines = [LINE.match(part) for part in redraws if part.startswith("sdgc: ") and "/12 " in part]
    assert lines and all(lines), shown
    assert (lines[-1][1], lines[-1][3]) == ("12", "100"), shown
    assert "sdgc: complete, 12 of 12 frames" in shown, shown


def jq_reads_every_line_while_progress_stays_whole(work):
    jq = shutil.which("jq")
    if not jq:
        print("quiet_logs: jq is not installed: its check is skipped")
        return
    master, slave = pty.openpty()
    folder = os.path.join(work, "jq")
    sd = subprocess.Popen([SDGC, SCENE, *SMALL, "-n", "10", "-o", folder, "--manifest-stdout",
                           "--progress-every", "2"], stdout=subprocess.PIPE, stderr=slave)
    jqp = subprocess.run([jq, "-c", ".index"], stdin=sd.stdout, capture_output=True, text=True)
    sd.stdout.close()
    os.close(slave)
    shown = read_all(master).decode()
    os.close(master)
    assert sd.wait() == 0 and jqp.returncode == 0, (shown, jqp.stderr)
    assert jqp.stdout.split() == [str(i) for i in range(10)], jqp.stdout
    assert "\r" not in shown.replace("\r\n", "\n"), f"a redrawn line beside jq's output: {shown!r}"
    assert len(progress_lines(shown.replace("\r\n", "\n"))) == 5, shown


def stop_mid_run(folder, signo):
    """Start a run of FRAMES frames, read three of its manifest lines from
    a one-page pipe, then send `signo` and read the rest; its exit status
    and standard error."""
    err_path = folder + ".err"
    with open(err_path, "wb") as err:
        proc = subprocess.Popen([SDGC, SCENE, *SMALL, "-n", str(FRAMES), "-o", folder, "--manifest-stdout"],
                                stdout=subprocess.PIPE, stderr=err)
        try:
            fcntl.fcntl(proc.stdout.fileno(), fcntl.F_SETPIPE_SZ, 4096)
        except (AttributeError, OSError):
            pass  # 64 KiB then: a dozen lines more in flight, still far from the end
        for _ in range(3):
            proc.stdout.readline()
        proc.send_signal(signo)
        proc.stdout.read()
        status = proc.wait()
    with open(err_path) as f:
        return status, f.read()


def same_tree(a, b):
    """Every file of a in b and the other way round, byte for byte."""
    cmp = filecmp.dircmp(a, b)
    if cmp.left_only or cmp.right_only or cmp.funny_files:
        return False
    _, mismatch, errors = filecmp.cmpfiles(a, b, cmp.common_files, shallow=False)
    return not mismatch and not errors and all(same_tree(os.path.join(a, d), os.path.join(b, d))
                                               for d in cmp.common_dirs)


def stopped_run_gives_the_command_that_completes_it(work, signo, name):
    reference = os.path.join(work, "reference")
    if not os.path.isdir(reference):
        r = sdgc(["-n", str(FRAMES), "-o", reference], capture_output=True)
        assert r.returncode == 0, r.stderr
    folder = os.path.join(work, name)
    status, err = stop_mid_run(folder, signo)
    assert status == 128 + signo, (status, err)
    summary = re.search(rf"^sdgc: interrupted by {name}, (\d+) of {FRAMES} frames in {re.escape(folder)}: ",
                        err, re.M)
    assert summary, err
    done = int(summary[1])
    assert 3 <= done < FRAMES, err
    with open(os.path.join(folder, "frames.jsonl"), "rb") as f:
        assert f.read().count(b"\n") == done, "the summary's count is not the manifest's"
    command = re.search(r"^sdgc: to resume: (.*)$", err, re.M)
    assert command, err
    resumed = subprocess.run(command[1], shell=True, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert resumed.stdout == "", "the resumed run printed on stdout"
    assert f"sdgc: complete, {FRAMES} of {FRAMES} frames in {folder}: {FRAMES - done} written" in \
        resumed.stderr, resumed.stderr
    assert "to resume" not in resumed.stderr, resumed.stderr
    assert same_tree(reference, folder), f"{folder} is not {reference}, byte for byte"


def sigint_summary_gives_the_command_that_completes_it(work):
    stopped_run_gives_the_command_that_completes_it(work, signal.SIGINT, "SIGINT")


def sigterm_summary_gives_the_command_that_completes_it(work):
    stopped_run_gives_the_command_that_completes_it(work, signal.SIGTERM, "SIGTERM")


CHECKS = [stdout_is_empty_by_default, manifest_stdout_prints_exactly_the_manifest_lines,
          manifest_stdout_refuses_the_tar_stream, log_progress_lines_come_every_n_frames_and_parse,
          terminal_progress_is_redrawn_in_place_up_to_100_percent,
          jq_reads_every_line_while_progress_stays_whole,
          sigint_summary_gives_the_command_that_completes_it,
          sigterm_summary_gives_the_command_that_completes_it]


def main():
    if not SDGC or not ROOT:
        print("quiet_logs: SDGC and SDGC_SOURCE_ROOT are not set (run it through meson test)")
        return 77
    failed = 0
    with tempfile.TemporaryDirectory(prefix="sdgc-quiet-") as work:
        for check in CHECKS:
            try:
                check(work)
                print(f"ok   {check.__name__}")
            except AssertionError as e:
                failed += 1
                print(f"FAIL {check.__name__}: {e}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
