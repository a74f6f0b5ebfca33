"""End-to-end tests of the two-process pipeline (mrvs_run -> mrvs_camera serve + mrvs_controller over LCM).

Each case runs inside a private network namespace (netns.sh) and is one ctest:
    netns.sh /usr/bin/python3 e2e.py CASE --bin BUILD/bin --tools BUILD/tests --work DIR
Run from the source tree (config/ paths resolve). Numbers are compared with the exact linear counterpart
(mrvs_analyze simulate, which mrvs_run runs for its plots) and with each other.
"""
import argparse
import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time

CASES = {}
LCM_URL = "udpm://239.255.76.67:7667?ttl=0"


def case(fn):
    CASES[fn.__name__] = fn
    return fn


class Failure(Exception):
    pass


def check(cond, message):
    if not cond:
        raise Failure(message)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    check(len(rows) >= 2, f"{path}: no data rows")
    header = rows[0]
    for n, r in enumerate(rows[1:], start=2):
        check(len(r) == len(header), f"{path}:{n}: {len(r)} cells, header has {len(header)}")
    return header, rows[1:]


def column(path, name):
    header, rows = read_csv(path)
    i = header.index(name)
    return [float(r[i]) for r in rows]


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def video_frames(path):
    r = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                        "stream=codec_name,nb_read_frames", "-of", "json", path], capture_output=True, text=True)
    check(r.returncode == 0, f"ffprobe cannot read {path}: {r.stderr.strip()}")
    s = json.loads(r.stdout)["streams"][0]
    return s["codec_name"], int(s["nb_read_frames"])


class Ctx:
    def __init__(self, args):
        self.bin = args.bin
        self.tools = args.tools
        self.work = args.work

    def out(self, name):
        d = os.path.join(self.work, name)
        shutil.rmtree(d, ignore_errors=True)
        return d

    def run_cmd(self, config, out, sets=(), extra=(), timeout=300):
        cmd = [os.path.join(self.bin, "mrvs_run"), "--config", config, "--out", out]
        for s in sets:
            cmd += ["--set", s]
        cmd += list(extra)
        return cmd

    def run(self, config, out, sets=(), extra=(), timeout=300, expect_rc=0):
        cmd = self.run_cmd(config, out, sets, extra)
        t0 = time.monotonic()
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        wall = time.monotonic() - t0
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
        check(r.returncode == expect_rc, f"{' '.join(cmd)}: exit {r.returncode}, expected {expect_rc}")
        return r, wall


def pids_of(pattern):
    r = subprocess.run(["pgrep", "-f", pattern], capture_output=True, text=True)
    return [int(p) for p in r.stdout.split()]


def assert_logs_parse(out, frames_min=1):
    _, err_rows = read_csv(os.path.join(out, "errors.csv"))
    _, frame_rows = read_csv(os.path.join(out, "frames.csv"))
    read_csv(os.path.join(out, "timing.csv"))
    check(len(frame_rows) >= frames_min, f"frames.csv has {len(frame_rows)} rows, expected >= {frames_min}")
    return err_rows, frame_rows


# ---------------------------------------------------------------------------------------------------------
# Paper Fig. 9 scenarios: each run is checked against its exact linear counterpart; the comparison across
# controllers is its own case (it reads the three runs' outputs, ctest fixtures order them).

def noise_allowance(s):
    """The part of the steady-state error that measurement noise alone explains for the feedforward
    controller when frames before t0 are dropped: its latched estimate comes from the fewer frames left,
    so the image's measurement noise (sigma, measured against the truth in this run) stays in u_ff for
    good, with the design's least-squares noise gain (computed for the full set of frames, so this is a
    lower bound of the dropped case's gain); the +1 is C2's own closed loop passing the noise after the
    switch. Zero for the other controllers, whose internal model or regulator averages the noise out."""
    gain = s.get("design", {}).get("estimator_noise_gain")
    if gain is None:
        return 0.0
    return (gain + 1.0) * s["measurement_error_rms_m"]


def fig9(ctx, name, ratio_max):
    out = ctx.out(name)
    ctx.run(f"config/{name}.yaml", out)
    s = summary(out)
    check(s["complete"], "run incomplete")
    check(s["frames_total"] == 250 and s["frames_done"] == 250, f"frames {s['frames_done']}/{s['frames_total']}")
    check(s["frames_valid"] == 250, f"valid frames {s['frames_valid']} of 250 (the target must stay in view)")
    rms, lin = s["errors"]["steady_rms_m"], s["linear"]["steady_rms_m"]
    print(f"{name}: steady RMS {rms * 1e3:.4f} mm, linear {lin * 1e3:.4f} mm, ratio {rms / lin:.3f} "
          f"(measurement noise {s['measurement_error_rms_m'] * 1e6:.1f} um)")
    check(rms <= ratio_max * lin, f"steady RMS {rms:.3e} m is more than {ratio_max}x the linear {lin:.3e} m")
    # Independent recomputation of the steady-state RMS from errors.csv (last base period).
    t = column(os.path.join(out, "errors.csv"), "t_sec")
    ex = column(os.path.join(out, "errors.csv"), "e_x")
    ey = column(os.path.join(out, "errors.csv"), "e_y")
    sel = [i for i in range(len(t)) if t[i] >= t[-1] - 1.0 - 1e-9]
    rms2 = math.sqrt(sum(ex[i] ** 2 + ey[i] ** 2 for i in sel) / len(sel))
    check(abs(rms2 - rms) <= 1e-12 + 1e-9 * rms, f"summary RMS {rms} differs from errors.csv's {rms2}")
    # Outputs: videos with one frame per Ty, plots.
    for v in ("camera.mp4", "world.mp4"):
        codec, n = video_frames(os.path.join(out, v))
        check(codec == "h264" and n == 250, f"{v}: {codec}, {n} frames (expected h264, 250)")
    for p in ("errors.png", "errors_steady.png"):
        check(os.path.getsize(os.path.join(out, p)) > 10000, f"{p} missing or empty")
    return s


@case
def fig9_feedforward(ctx):
    s = fig9(ctx, "paper_fig9_feedforward", 3.0)
    e = s["errors"]
    print(f"switch at {e['switch_instant_sec']} s: error before {e['error_at_switch_m']:.4f} m, "
          f"peak after {e['peak_after_switch_m']:.4f} m, settled {e['settle_after_switch_sec']:.3f} s after")
    check(abs(e["switch_instant_sec"] - 0.52) < 1e-9 or abs(e["switch_instant_sec"] - 0.5) < 1e-9,
          "switch instant not on the frame grid at or after t0 = 0.5 s")
    check(e["settle_after_switch_sec"] <= 0.5, f"settles {e['settle_after_switch_sec']} s after the switch (> 0.5 s)")
    check(e["peak_after_switch_m"] <= e["error_at_switch_m"],
          f"bump after the switch {e['peak_after_switch_m']} m > error at the switch {e['error_at_switch_m']} m")


@case
def fig9_feedback(ctx):
    fig9(ctx, "paper_fig9_feedback", 3.0)


@case
def fig9_single_rate(ctx):
    s = fig9(ctx, "paper_fig9_single_rate", 1.25)
    rms, lin = s["errors"]["steady_rms_m"], s["linear"]["steady_rms_m"]
    check(rms >= lin / 1.25, f"single-rate RMS {rms} more than 25 % below its linear value {lin}")


@case
def fig9_compare(ctx):
    # The multirate controllers at least 20 dB below the single-rate one.
    sr = summary(os.path.join(ctx.work, "paper_fig9_single_rate"))["errors"]["steady_rms_m"]
    for name in ("paper_fig9_feedforward", "paper_fig9_feedback"):
        mr = summary(os.path.join(ctx.work, name))["errors"]["steady_rms_m"]
        print(f"{name}: {mr * 1e3:.4f} mm vs single rate {sr * 1e3:.4f} mm: {20 * math.log10(sr / mr):.1f} dB")
        check(mr * 10 <= sr, f"{name} RMS {mr} is not 10x below single rate {sr}")


# ---------------------------------------------------------------------------------------------------------

@case
def repeatable(ctx):
    outs = []
    for k in range(2):
        out = ctx.out(f"repeat_{k}")
        ctx.run("config/default.yaml", out, sets=["duration_sec=2.0", "output.plots=false"])
        outs.append(out)
    for f in ("errors.csv", "frames.csv", "camera.mp4", "world.mp4"):
        a = open(os.path.join(outs[0], f), "rb").read()
        b = open(os.path.join(outs[1], f), "rb").read()
        check(a == b, f"{f} differs between two runs of the same scenario")
    check(open(os.path.join(outs[0], "timing.csv")).read() != "", "timing.csv empty")


@case
def camera_killed(ctx):
    out = ctx.out("camera_killed")
    cmd = ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=600", "output.plots=false",
                                                        "pipeline.peer_timeout_sec=2.0"])
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Wait until frames are being logged, then kill the camera process hard.
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (os.path.exists(os.path.join(out, "frames.csv")) and
                                               os.path.getsize(os.path.join(out, "frames.csv")) > 2000):
        time.sleep(0.05)
    cams = [pid for pid in pids_of("mrvs_camera serve") if f"--out {out}" in open(f"/proc/{pid}/cmdline").read().replace("\0", " ")]
    check(len(cams) == 1, f"found {len(cams)} camera processes")
    os.kill(cams[0], signal.SIGKILL)
    t_kill = time.monotonic()
    stdout, stderr = p.communicate(timeout=60)
    stopped_after = time.monotonic() - t_kill
    print(stdout)
    print(stderr, file=sys.stderr)
    check(p.returncode != 0, "mrvs_run exited 0 after the camera was killed")
    check(stopped_after <= 5.0 + 2.0, f"stopped {stopped_after:.1f} s after the kill")
    s = summary(out)
    print(f"controller stopped {stopped_after:.2f} s after the kill: {s['error']}")
    check(not s["complete"], "summary not marked incomplete")
    check("camera did not answer frame" in s["error"], f"unclear error: {s['error']}")
    check("mrvs_controller: error: the camera did not answer frame" in stderr, f"no clear error line: {stderr}")
    err_rows, frame_rows = assert_logs_parse(out, frames_min=10)
    # Logs complete up to the last frame: one errors.csv row per arm step of every logged frame.
    check(len(err_rows) == 40 * s["frames_done"], f"{len(err_rows)} error rows for {s['frames_done']} frames")
    check(len(frame_rows) == s["frames_done"], f"{len(frame_rows)} frame rows, summary says {s['frames_done']}")
    codec, n = video_frames(os.path.join(out, "world.mp4"))
    check(n == s["frames_done"], f"world.mp4 has {n} frames for {s['frames_done']} frames done")


@case
def bad_messages(ctx):
    out = ctx.out("bad_messages")
    cmd = ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=4.0", "output.plots=false"],
                      extra=["--lcm-url", LCM_URL, "--realtime"])
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    noise = subprocess.run([os.path.join(ctx.tools, "bus_noise"), LCM_URL, "2.5", "200"], capture_output=True,
                           text=True, timeout=30)
    check(noise.returncode == 0, f"bus_noise failed: {noise.stderr}")
    sent = int(noise.stdout.strip())
    stdout, stderr = p.communicate(timeout=60)
    print(stdout)
    check(p.returncode == 0, f"mrvs_run failed under bus noise: {stderr}")
    s = summary(out)
    check(s["complete"] and s["frames_valid"] == s["frames_total"], "run incomplete or frames invalid")
    # Two thirds of the noise goes to channels each process subscribes (camera: capture + control;
    # controller: feature + control); every such message must be counted, none may pass.
    ctl, cam = s["bad_messages"], s["camera"]["bad_messages"]
    print(f"sent {sent} noise messages; counted: controller {ctl}, camera {cam}")
    check(ctl > 0 and cam > 0, "noise not counted")
    check(ctl <= sent and cam <= sent, "counted more bad messages than sent")
    check("bad messages" in stdout, "summary does not show the bad-message counts")


@case
def sigint(ctx):
    out = ctx.out("sigint")
    cmd = ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=600", "output.plots=false"])
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (os.path.exists(os.path.join(out, "frames.csv")) and
                                               os.path.getsize(os.path.join(out, "frames.csv")) > 2000):
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=30)
    print(stdout)
    print(stderr, file=sys.stderr)
    check(p.returncode != 0, "mrvs_run exited 0 after SIGINT")
    check("interrupted" in stderr, f"no clear message: {stderr}")
    time.sleep(0.2)
    check(not [pid for pid in pids_of("mrvs_camera serve|mrvs_controller")
               if f"--out {out}" in open(f"/proc/{pid}/cmdline").read().replace("\0", " ")],
          "child processes still running after SIGINT")
    s = summary(out)
    check(not s["complete"], "summary not marked incomplete")
    assert_logs_parse(out, frames_min=10)
    for v in ("camera.mp4", "world.mp4"):
        codec, n = video_frames(os.path.join(out, v))
        check(codec == "h264" and n >= s["frames_done"] - 1, f"{v}: {n} frames for {s['frames_done']} done")


@case
def frame_drops(ctx):
    out = ctx.out("frame_drops")
    ctx.run("config/default.yaml", out, sets=["faults.drop_every=5", "faults.drop_frames=[101, 102, 103]"])
    s = summary(out)
    # Frames 5, 10, ..., 245 (49) and 101-103 (3, none a multiple of 5): 52 of 250.
    expected = len({i for i in range(1, 250) if i % 5 == 0} | {101, 102, 103})
    check(s["complete"], "run incomplete")
    check(s["frames_dropped"] == expected, f"{s['frames_dropped']} frames dropped, expected {expected}")
    check(s["frames_valid"] == 250 - expected, f"{s['frames_valid']} valid")
    _, rows = read_csv(os.path.join(out, "frames.csv"))
    header = read_csv(os.path.join(out, "frames.csv"))[0]
    dropped = [int(float(r[0])) for r in rows if r[header.index("valid")] == "0"]
    check(sorted(dropped) == sorted({i for i in range(1, 250) if i % 5 == 0} | {101, 102, 103}), "wrong frames dropped")
    # Recovers: the steady state still rejects the motion (within 3x of the linear model without drops).
    rms, lin = s["errors"]["steady_rms_m"], s["linear"]["steady_rms_m"]
    noise = noise_allowance(s)
    print(f"with drops: steady RMS {rms * 1e3:.4f} mm, linear {lin * 1e3:.4f} mm, noise allowance {noise * 1e3:.4f} mm")
    check(rms <= 3.0 * lin + noise, f"steady RMS {rms} with drops > 3x linear {lin} + noise allowance {noise}")


@case
def target_leaves_image(ctx):
    # A narrow field of view (f = 4000 px: +-0.12 m x +-0.09 m at 1 m) and a fast target (0.15 m sine at
    # 1 Hz, starting under the camera): it is in view at first, then the tracking error carries it out of
    # the image. Every such frame is invalid with a reason and no centre; the controller runs on its
    # prediction; the run completes.
    out = ctx.out("target_leaves")
    ctx.run("config/default.yaml", out, sets=["camera.focal_px=4000", "duration_sec=2.0", "output.plots=false",
                                              "target.type=sine", "target.radius_m=~", "target.amplitude_m=[0.15, 0.0]",
                                              "target.center_m=[0.285148, 0.402098]"])
    s = summary(out)
    check(s["complete"], "run incomplete")
    check(s["frames_invalid"] > 0 and s["frames_valid"] > 0, f"valid {s['frames_valid']}, invalid {s['frames_invalid']}")
    header, rows = read_csv(os.path.join(out, "frames.csv"))
    valid = [r[header.index("valid")] == "1" for r in rows]
    check(valid[0], "the target must start in view")
    reasons = {r[header.index("reason")] for r in rows if r[header.index("valid")] == "0"}
    print("reasons:", reasons, f"invalid frames {s['frames_invalid']} of {s['frames_total']}")
    check(all(reasons), "an invalid frame without a reason")
    for r in rows:
        if r[header.index("valid")] == "0":
            check(r[header.index("u_px")] == "nan", "an invalid frame reports a centre")


@case
def realtime(ctx):
    # --realtime paces simulated time to the wall clock: a 1 s scenario takes at least 1 s and the summary
    # reports a real-time factor of about 1 (the lower bound is the pacing rule itself, not a speed test).
    out = ctx.out("realtime")
    ctx.run("config/default.yaml", out, sets=["duration_sec=1.0", "output.plots=false"], extra=["--realtime"])
    s = summary(out)
    print(f"realtime: {s['simulated_sec']} s simulated in {s['wall_sec']:.3f} s")
    check(s["realtime_paced"] and s["complete"], "run not paced or incomplete")
    check(s["wall_sec"] >= s["simulated_sec"] - s["timing"]["output_period_sec"],
          f"paced run took {s['wall_sec']} s for {s['simulated_sec']} s simulated")


@case
def lcm_log(ctx):
    # --lcm-log records every message in LCM's log file format: events of
    # [sync 0xEDA1DA01][event number int64][timestamp us int64][channel len int32][data len int32][channel][data].
    import struct
    out = ctx.out("lcm_log")
    log = os.path.join(out, "run.lcmlog")
    os.makedirs(out, exist_ok=True)
    ctx.run("config/default.yaml", out, sets=["duration_sec=1.0", "output.plots=false"], extra=["--lcm-log", log])
    counts = {}
    with open(log, "rb") as f:
        data = f.read()
    pos = 0
    while pos < len(data):
        sync, num, ts, clen, dlen = struct.unpack_from(">IqqII", data, pos)
        check(sync == 0xEDA1DA01, f"bad sync word at byte {pos}")
        pos += 28
        ch = data[pos:pos + clen].decode()
        pos += clen + dlen
        counts[ch] = counts.get(ch, 0) + 1
    print("events per channel:", counts)
    frames = summary(out)["frames_total"]
    check(counts.get("MRVS_CAPTURE", 0) >= frames and counts.get("MRVS_FEATURE", 0) >= frames,
          f"log misses frames: {counts}")
    check(counts.get("MRVS_ARM_STATE", 0) >= 20, "arm state not published at 25 Hz")
    check(counts.get("MRVS_CONTROL", 0) >= 2, "no READY/STOP/DONE in the log")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", choices=sorted(CASES))
    ap.add_argument("--bin", required=True)
    ap.add_argument("--tools", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    try:
        CASES[args.case](Ctx(args))
    except Failure as e:
        print(f"FAIL {args.case}: {e}")
        print("0 passed, 1 failed")
        return 1
    print(f"PASS {args.case}")
    print("1 passed, 0 failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
