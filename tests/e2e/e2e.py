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
import filecmp
import os
import re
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

    def run(self, config, out, sets=(), extra=(), timeout=300, expect_rc=0, env=None):
        cmd = self.run_cmd(config, out, sets, extra)
        t0 = time.monotonic()
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                           env=None if env is None else {**os.environ, **env})
        wall = time.monotonic() - t0
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
        check(r.returncode == expect_rc, f"{' '.join(cmd)}: exit {r.returncode}, expected {expect_rc}")
        return r, wall


def fifo_allowed(priority, reset_on_fork):
    """Whether a process started here may take SCHED_FIFO at `priority` (root, CAP_SYS_NICE or an RLIMIT_RTPRIO
    limit, and a cgroup that allows real-time tasks), asked of a child with the same rights as the run's
    processes: the one answer their scheduling line may give on this machine."""
    flags = "os.SCHED_FIFO | os.SCHED_RESET_ON_FORK" if reset_on_fork else "os.SCHED_FIFO"
    r = subprocess.run([sys.executable, "-c", f"import os; os.sched_setscheduler(0, {flags}, os.sched_param({priority}))"],
                       capture_output=True, text=True)
    return r.returncode == 0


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
    # 250 frames: duration_sec = 10 s of config/paper_fig9_*.yaml at Ty = 40 ms, every one done and, with no
    # image noise and no faults, every one valid.
    check(s["frames_total"] == 250 and s["frames_done"] == 250, f"frames {s['frames_done']}/{s['frames_total']}")
    check(s["frames_valid"] == 250, f"valid frames {s['frames_valid']} of 250 (the target must stay in view)")
    rms, lin = s["errors"]["steady_rms_m"], s["linear"]["steady_rms_m"]
    print(f"{name}: steady RMS {rms * 1e3:.4f} mm, linear {lin * 1e3:.4f} mm, ratio {rms / lin:.3f} "
          f"(measurement noise {s['measurement_error_rms_m'] * 1e6:.1f} um)")
    check(rms <= ratio_max * lin, f"steady RMS {rms:.3e} m is more than {ratio_max}x the linear {lin:.3e} m")
    # Independent recomputation of the steady-state RMS from errors.csv over the last base period T0 (the
    # samples from t_end - T0 on, with the 1e-9 s of summary/metrics.cc for t = k h in double arithmetic).
    # The same samples summed in another order: equal to round-off, 1e-9 relative (1e-12 m absolute for an
    # RMS near zero).
    t = column(os.path.join(out, "errors.csv"), "t_sec")
    ex = column(os.path.join(out, "errors.csv"), "e_x")
    ey = column(os.path.join(out, "errors.csv"), "e_y")
    t0 = s["timing"]["base_period_sec"]
    sel = [i for i in range(len(t)) if t[i] >= t[-1] - t0 - 1e-9]
    rms2 = math.sqrt(sum(ex[i] ** 2 + ey[i] ** 2 for i in sel) / len(sel))
    check(abs(rms2 - rms) <= 1e-12 + 1e-9 * rms, f"summary RMS {rms} differs from errors.csv's {rms2}")
    # Outputs: videos with one frame per Ty (the 250 frames above), plots.
    for v in ("camera.mp4", "world.mp4"):
        codec, n = video_frames(os.path.join(out, v))
        check(codec == "h264" and n == 250, f"{v}: {codec}, {n} frames (expected h264, 250)")
    for p in ("errors.svg", "errors_steady.svg"):
        svg_figure(os.path.join(out, p))
    return s


def svg_figure(path):
    """A run's figure: a well-formed SVG of two axes, each with the pipeline's line and the linear model's."""
    import xml.etree.ElementTree as ET
    check(os.path.exists(path), f"{path} missing")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        check(False, f"{path} is not well-formed XML: {e}")
    ns = "{http://www.w3.org/2000/svg}"
    check(root.tag == ns + "svg" and float(root.get("width")) > 0, f"{path} is not an SVG document")
    # The data lines: pipeline/run_figures.cc draws two axes (e_x, e_y), each with the pipeline's line and the
    # linear model's, so exactly four lines of more than 10 points (a second copy of one, or a missing one,
    # fails); markers are circles, and nothing else of the figure is a polyline that long.
    lines = [p for p in root.iter(ns + "polyline") if len(p.get("points", "").split()) > 10]
    check(len(lines) == 4, f"{path}: {len(lines)} lines drawn (expected 2 per axis)")


@case
def fig9_feedforward(ctx):
    s = fig9(ctx, "paper_fig9_feedforward", FIG9_MULTIRATE_RATIO_MAX)
    e = s["errors"]
    print(f"switch at {e['switch_instant_sec']} s: error before {e['error_at_switch_m']:.4f} m, "
          f"peak after {e['peak_after_switch_m']:.4f} m, settled {e['settle_after_switch_sec']:.3f} s after")
    # The switch closes at the first frame instant i Ty at or after t0 (Sec. 3.2): t0 = 0.5 s is not on the
    # 40 ms grid, so 13 Ty = 0.52 s. (1e-9 s: the instant is i Ty in double arithmetic.)
    import yaml
    with open(s["scenario_file"]) as f:  # the scenario the run was given
        t0 = yaml.safe_load(f)["controller"]["switch_time_sec"]
    ty = s["timing"]["output_period_sec"]
    expected = math.ceil(t0 / ty - 1e-9) * ty
    check(abs(e["switch_instant_sec"] - expected) < 1e-9,
          f"switch at {e['switch_instant_sec']} s, not at the first frame instant at or after t0 = {t0} s "
          f"({expected:.2f} s)")
    # Paper Fig. 9(a): the feedforward controller's error converges quickly after the switch. The exact linear
    # model (linear/errors.csv, the same rule: the last time |e| leaves the band max(2 steady max, 1 mm)) settles
    # 0.431 s after the switch, set by C2's poles (-15 and -20 rad/s); the pipeline measured the same 0.431 s.
    # 0.5 s leaves 69 ms, under two frames, for the real loop's departures from it.
    check(e["settle_after_switch_sec"] <= 0.5, f"settles {e['settle_after_switch_sec']} s after the switch (> 0.5 s)")
    # The switch adds no bump: C2's state is set from the estimate at the switch (docs/CONTROL.md, section 6),
    # so after it |e| only decays from where it was (the linear model: 0.0802 m at most after the switch, 0.0807 m
    # in the base period before it). No margin: the order itself is the property.
    check(e["peak_after_switch_m"] <= e["error_at_switch_m"],
          f"bump after the switch {e['peak_after_switch_m']} m > error at the switch {e['error_at_switch_m']} m")


# The multirate controllers' steady-state RMS against the exact linear model's (0.010 mm, zero at the rejection
# points): what the pipeline adds is the image's measurement noise (about 3.3 um RMS on the target plane at
# f = 1600 px), passed by the loop and, for the feedforward controller, kept in its latched estimate
# (design.estimator_noise_gain). Measured: 1.46x (feedback) and 1.84x (feedforward; README.md, "What to
# expect"). The bound 3.0x leaves 1.6x margin on the larger, for a renderer or extractor that moves the feature
# error by tens of percent, and still fails a loop that stops rejecting between the frames (the single-rate
# controller's error is 25x the multirate's linear value).
FIG9_MULTIRATE_RATIO_MAX = 3.0
# The single-rate controller's error (0.254 mm) is its intersample error, which the exact linear model computes
# itself; the measurement noise adds to it in quadrature, under 0.1 %. Measured ratio 1.000. +-25 % (both ways,
# fig9_single_rate) is the margin for the nonlinear arm against the linear model's plant.
FIG9_SINGLE_RATE_RATIO_MAX = 1.25


@case
def fig9_feedback(ctx):
    fig9(ctx, "paper_fig9_feedback", FIG9_MULTIRATE_RATIO_MAX)


@case
def fig9_single_rate(ctx):
    s = fig9(ctx, "paper_fig9_single_rate", FIG9_SINGLE_RATE_RATIO_MAX)
    rms, lin = s["errors"]["steady_rms_m"], s["linear"]["steady_rms_m"]
    check(rms >= lin / FIG9_SINGLE_RATE_RATIO_MAX, f"single-rate RMS {rms} more than 25 % below its linear value {lin}")


@case
def fig9_compare(ctx):
    # The multirate controllers at least 20 dB below the single-rate one (paper Fig. 9(b): the intersample
    # error is much smaller than the single-rate controller's). The exact linear model gives 28 dB (0.0099 mm
    # against 0.246 mm, docs/CONTROL.md section 10); the pipeline measured 24.7 dB (feedback) and 22.6 dB
    # (feedforward), the image noise taking the rest. 20 dB (a factor 10) leaves 2.6 dB of margin.
    sr = summary(os.path.join(ctx.work, "paper_fig9_single_rate"))["errors"]["steady_rms_m"]
    for name in ("paper_fig9_feedforward", "paper_fig9_feedback"):
        mr = summary(os.path.join(ctx.work, name))["errors"]["steady_rms_m"]
        print(f"{name}: {mr * 1e3:.4f} mm vs single rate {sr * 1e3:.4f} mm: {20 * math.log10(sr / mr):.1f} dB")
        check(mr * 10 <= sr, f"{name} RMS {mr} is not 10x below single rate {sr}")


# ---------------------------------------------------------------------------------------------------------

@case
def repeatable(ctx):
    # Two runs of one scenario give the same bytes; the second with the loop's threads at the ordinary
    # priority (MRVS_LOOP_PRIORITY=normal), which changes how fast, never what.
    outs = []
    for k, env in enumerate((None, {"MRVS_LOOP_PRIORITY": "normal"})):
        out = ctx.out(f"repeat_{k}")
        ctx.run("config/default.yaml", out, sets=["duration_sec=2.0", "output.plots=false"], env=env)
        outs.append(out)
    for f in ("errors.csv", "frames.csv", "camera.mp4", "world.mp4"):
        a = open(os.path.join(outs[0], f), "rb").read()
        b = open(os.path.join(outs[1], f), "rb").read()
        check(a == b, f"{f} differs between two runs of the same scenario")
    check(open(os.path.join(outs[0], "timing.csv")).read() != "", "timing.csv empty")
    first, second = summary(outs[0]), summary(outs[1])
    for s in (first, second):
        print(f"loop: {s['loop_scheduling']}, camera: {s['camera']['scheduling']}")
    # By default SCHED_FIFO at pipeline/scheduling.h's kCriticalPathPriority (5) where a process may take it
    # (root, as in CI), else a refusal that says so: which one this machine gives is asked of a child first,
    # so that a run that should have got SCHED_FIFO and did not fails.
    fifo = fifo_allowed(5, reset_on_fork=True)
    for got in (first["loop_scheduling"], first["camera"]["scheduling"]):
        check(got == "SCHED_FIFO priority 5" if fifo else got.startswith("SCHED_OTHER: SCHED_FIFO refused: "),
              f"scheduling: {got!r} (SCHED_FIFO priority 5 {'allowed' if fifo else 'refused'} here)")
    check(second["loop_scheduling"] == second["camera"]["scheduling"] == "SCHED_OTHER: MRVS_LOOP_PRIORITY=normal",
          f"with MRVS_LOOP_PRIORITY=normal: {second['loop_scheduling']!r}, {second['camera']['scheduling']!r}")
    bad = ctx.out("repeat_bad")
    r, _ = ctx.run("config/default.yaml", bad, sets=["duration_sec=2.0"], expect_rc=2,
                   env={"MRVS_LOOP_PRIORITY": "high"})
    check("MRVS_LOOP_PRIORITY=high: use fifo (the default) or normal" in r.stderr, f"unclear error: {r.stderr}")


@case
def reproduce(ctx):
    # A run folder reproduces itself: scenario.yaml is the resolved scenario (every key, defaults included,
    # after --set), and `--config DIR/scenario.yaml` gives byte-identical logs and videos. Seeded image
    # noise and an override make the check depend on the seed and the override being recorded.
    sets = ["duration_sec=2.0", "camera.noise_stddev=3", "seed=5", "output.plots=false"]
    a = ctx.out("reproduce_a")
    ctx.run("config/default.yaml", a, sets=sets)
    scenario = os.path.join(a, "scenario.yaml")
    text = open(scenario).read()
    header = [l for l in text.splitlines() if l.startswith("#")]
    check(any(l.startswith("# command: mrvs_run --config config/default.yaml --out ") and "--set seed=5" in l
              for l in header), f"scenario.yaml does not record the command line: {header}")
    check(any(l.startswith("# mrvs ") for l in header), f"scenario.yaml does not record the version: {header}")
    for key in ("  noise_stddev: 3\n", "seed: 5\n", "duration_sec: 2\n", "  blur_sigma_px: 0\n",
                "  dir: \"" + a + "\"\n", "  plots: false\n"):
        check(key in text, f"scenario.yaml lacks {key!r}")
    s = summary(a)
    prov = s["provenance"]
    check(prov["overrides"] == sets, f"summary.json provenance overrides: {prov['overrides']}")
    check(prov["scenario_hash"] == s["scenario_hash"], "provenance and summary disagree on the hash")
    check(prov["mrvs_version"] != "", "no version in the provenance")
    # --print-scenario prints the same resolved scenario (without the comment header) and exits 0.
    r = subprocess.run([os.path.join(ctx.bin, "mrvs_run"), "--config", "config/default.yaml", "--out", a,
                        "--print-scenario"] + sum([["--set", x] for x in sets], []),
                       capture_output=True, text=True, timeout=60)
    check(r.returncode == 0, f"--print-scenario: exit {r.returncode}: {r.stderr}")
    body = "\n".join(l for l in text.splitlines() if not l.startswith("#")) + "\n"
    check(r.stdout == body, "--print-scenario differs from scenario.yaml")
    b = ctx.out("reproduce_b")
    ctx.run(scenario, b)
    same_files(a, b, ["errors.csv", "frames.csv", "camera.mp4", "world.mp4"])
    check(summary(b)["scenario_hash"] == s["scenario_hash"], "the reproduced run has another scenario hash")
    # Its own scenario.yaml is the same scenario (the folder aside).
    text_b = open(os.path.join(b, "scenario.yaml")).read()
    strip = lambda t: [l for l in t.splitlines() if not l.startswith("#") and not l.startswith("  dir: ")]
    check(strip(text) == strip(text_b), "the reproduced run's scenario.yaml differs")


def check_page(page):
    """Loads a page in headless Chromium (tests/e2e/check_page.py): no console error or exception, every
    image decoded (natural width > 0), every video at readyState 4 and playing (currentTime advances),
    every local link to an existing file."""
    r = subprocess.run(["/usr/bin/python3", os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_page.py"),
                        page, "--timeout", "90"], capture_output=True, text=True, timeout=180)
    print(r.stdout, r.stderr)
    check(r.returncode == 0, f"{page}: {r.stdout.strip().splitlines()[-1] if r.stdout.strip() else r.stderr}")
    return r.stdout


@case
def report(ctx):
    # report.html of a run: self-contained (no network: every image inline, videos and files by relative
    # path), loads in headless Chromium without a console error, its images decode, both videos play; the
    # figures it shows are the summary's. A run without videos and plots says so instead of breaking.
    out = ctx.out("report")
    ctx.run("config/default.yaml", out, sets=["duration_sec=2.0"])
    page = os.path.join(out, "report.html")
    check(os.path.exists(page), "no report.html")
    html = open(page, encoding="utf-8").read()
    for bad in ("http://", "https://", "//cdn"):
        check(bad not in html, f"report.html refers to the network ({bad})")
    check('<video' in html and 'src="camera.mp4"' in html and 'src="world.mp4"' in html, "the videos are not on the page")
    # The run's two figures, each inline as its own bytes (report.py embeds the file as a data: URI).
    import base64
    for fig in ("errors.svg", "errors_steady.svg"):
        with open(os.path.join(out, fig), "rb") as f:
            inline = "data:image/svg+xml;base64," + base64.b64encode(f.read()).decode("ascii")
        check(inline in html, f"{fig} is not inline on the page")
    s = summary(out)
    # Any CPU time at all: the page's process ran and was accounted (a missing entry reads as 0).
    check(s["resources"].get("report", {}).get("cpu_sec", 0) > 0, "the page's process is not in the resources")
    rms_mm = 1e3 * s["errors"]["steady_rms_m"]
    lin_mm = 1e3 * s["linear"]["steady_rms_m"]
    for v in (rms_mm, lin_mm):
        text = f"{v:.4g}"  # the page's tables give 4 significant digits (report.py fmt_num)
        check(text in html, f"the page does not show {text} mm")
    for f in ("scenario.yaml", "errors.csv", "frames.csv", "summary.json"):
        check(f'href="{f}"' in html, f"no link to {f}")
    # The scenario shown is the resolved scenario.yaml of the folder (its keys, read with PyYAML), not the
    # summary's fallback; the page names where it came from.
    check("not read" not in html and "from summary.json" not in html,
          "the page's scenario is not read from scenario.yaml: " +
          (re.search(r'<p class="note">.*?</p>', html) or re.search("$", html)).group(0))
    check(re.search(r'<p class="note">from <a [^>]*href="scenario.yaml"', html) is not None,
          "the page does not say its scenario is from scenario.yaml")
    out_text = check_page(page)
    for v in ("camera.mp4", "world.mp4"):
        check(any(l.startswith(f"ok    video {v}: readyState 4") and " plays " in l for l in out_text.splitlines()),
              f"{v} was not seen playing")
    # The checker itself fails on a broken page (a missing image, a missing video, a script error).
    broken = os.path.join(out, "broken.html")
    with open(broken, "w") as f:
        f.write(html.replace('src="world.mp4"', 'src="no_such.mp4"', 1)
                .replace("</body>", '<img src="no_such.png"><script>null.x()</script></body>', 1))
    r = subprocess.run(["/usr/bin/python3", os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_page.py"),
                        broken, "--timeout", "90"], capture_output=True, text=True, timeout=180)
    check(r.returncode == 1 and "FAILED" in r.stdout, f"check_page passed a broken page: {r.stdout}")
    os.remove(broken)
    # Without videos and plots.
    bare = ctx.out("report_bare")
    ctx.run("config/default.yaml", bare, sets=["duration_sec=1.0", "output.video=false", "output.plots=false"])
    html = open(os.path.join(bare, "report.html"), encoding="utf-8").read()
    check("<video" not in html and "output.video" in html, "a run without videos does not say so")
    check_page(os.path.join(bare, "report.html"))
    # output.report off: no page, and no Python process at all (the launcher's children are the camera and
    # the controller only); the summary and its linear counterpart are complete.
    r, _ = ctx.run("config/default.yaml", bare, sets=["duration_sec=1.0", "output.video=false", "output.plots=false",
                                                     "output.report=false"])
    check(not os.path.exists(os.path.join(bare, "report.html")), "output.report=false left a report.html")
    check("open in a browser" not in r.stdout, "output.report=false still points to a page")
    s = summary(bare)
    check(set(s["resources"]) >= {"camera", "controller", "launcher"} and "report" not in s["resources"],
          f"unexpected processes in the summary's resources: {sorted(s['resources'])}")
    check("linear" in s and "steady_rms_vs_linear" in s, "the linear counterpart is missing without the page")
    # The CPU time of the whole command is its own: a shell that burnt CPU in a child and then exec'd
    # mrvs_run hands that child's time on through getrusage; the total must not count it.
    cmd = ctx.run_cmd("config/default.yaml", bare, sets=["duration_sec=1.0", "output.video=false",
                                                         "output.plots=false", "output.report=false"])
    burn = "i=0; while [ $i -lt 400000 ]; do i=$((i+1)); done"  # about a second of CPU, in a child shell
    r = subprocess.run(["/bin/sh", "-c", f'/bin/sh -c "{burn}"; exec "$@"', "sh"] + cmd, capture_output=True,
                       text=True, timeout=300)
    check(r.returncode == 0, f"mrvs_run after a busy child: exit {r.returncode}: {r.stderr}")
    s = summary(bare)
    res = s["resources"]
    # The whole command's time before, during and after the loop: from the loop's ends on the monotonic
    # clock, the loop's own wall time, and adding up to the whole command's. The phases are differences of
    # the same clock readings (mrvs_run Account), so they agree to round-off of times of the order of the
    # machine's uptime: 1e-9 s.
    ph = s["command_phases"]
    check(abs(ph["loop_sec"] - s["wall_sec"]) < 1e-9 and ph["before_loop_sec"] > 0 and ph["after_loop_sec"] > 0
          and abs(ph["before_loop_sec"] + ph["loop_sec"] + ph["after_loop_sec"] - s["command_wall_sec"]) < 1e-9,
          f"command_phases {ph} against wall_sec {s['wall_sec']} and command_wall_sec {s['command_wall_sec']}")
    check(f"{ph['before_loop_sec']:.2f} s before the loop, {ph['after_loop_sec']:.2f} s after it" in r.stdout,
          f"the speed line does not give the phases: {r.stdout}")
    # The parts are all the processes of this run (the linear counterpart is a thread of the launcher's), so
    # they add up to the total to getrusage's microseconds (a few us measured). 0.1 s is far below the busy
    # child's second of CPU, which a total that counted it would carry.
    parts = sum(res[k]["cpu_sec"] for k in ("camera", "controller", "launcher"))
    check(abs(res["total_cpu_sec"] - parts) < 0.1,
          f"total_cpu_sec {res['total_cpu_sec']:.2f} for processes of {parts:.2f} CPU s in all")


@case
def by_hand(ctx):
    # The two processes started by hand with one run id, as docs/ARCHITECTURE.md shows: each says in one
    # line what it is doing, and the run completes; under mrvs_run they print no such line.
    out = ctx.out("by_hand")
    common = ["--config", "config/default.yaml", "--out", out, "--run-id", "byhand1", "--set", "duration_sec=1.0",
              "--lcm-url", LCM_URL]
    cam = subprocess.Popen([os.path.join(ctx.bin, "mrvs_camera"), "serve"] + common, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    ctl = subprocess.run([os.path.join(ctx.bin, "mrvs_controller")] + common, capture_output=True, text=True,
                         timeout=120)
    cam_out, cam_err = cam.communicate(timeout=60)
    print(ctl.stdout, ctl.stderr, cam_out, cam_err)
    check(ctl.returncode == 0 and cam.returncode == 0, f"exit {ctl.returncode} (controller), {cam.returncode} (camera)")
    first = lambda t: t.splitlines()[0] if t.strip() else ""
    check(first(cam_out).startswith("mrvs_camera: run byhand1: serving scenario default on ")
          and "waiting for its controller" in first(cam_out), f"camera's first line: {first(cam_out)!r}")
    check(first(ctl.stdout).startswith("mrvs_controller: run byhand1: waiting for its camera"),
          f"controller's first line: {first(ctl.stdout)!r}")
    check(summary(out)["complete"], "the run is not complete")
    check("seed: 1\n" in open(os.path.join(out, "scenario.yaml")).read(), "the controller wrote no scenario.yaml")
    r, _ = ctx.run("config/default.yaml", ctx.out("by_hand_run"), sets=["duration_sec=1.0", "output.plots=false"])
    check("waiting for its" not in r.stdout, "mrvs_run's children print their start lines")

    # --loop-fd (what mrvs_run gives the controller): 'L' as the loop begins; 'F' once the complete run's
    # summary.json is written, before the camera's DONE is waited for; then the end of the pipe.
    out = ctx.out("by_hand_loop_fd")
    common = ["--config", "config/default.yaml", "--out", out, "--run-id", "byhand2", "--set", "duration_sec=1.0",
              "--lcm-url", LCM_URL, "--quiet"]
    cam = subprocess.Popen([os.path.join(ctx.bin, "mrvs_camera"), "serve"] + common, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    rd, wr = os.pipe()
    ctl = subprocess.Popen([os.path.join(ctx.bin, "mrvs_controller")] + common + ["--loop-fd", str(wr)],
                           pass_fds=(wr,), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    os.close(wr)
    words = []
    while True:
        b = os.read(rd, 1)
        if not b:
            break
        words.append(b)
        if b == b"F":
            s = summary(out)  # 25 frames: duration_sec = 1.0 at config/default.yaml's Ty = 40 ms
            check(s["complete"] and s["frames_total"] == 25, f"'F' before the complete summary: {s.get('complete')}")
    os.close(rd)
    ctl.communicate(timeout=60)
    cam.communicate(timeout=60)
    check(ctl.returncode == 0 and cam.returncode == 0, f"exit {ctl.returncode} (controller), {cam.returncode} (camera)")
    check(words == [b"L", b"F"], f"the controller's words on --loop-fd: {words}")


def run_on_terminal(cmd, timeout=600):
    """Runs cmd with its stdout on a pseudo-terminal (as a user's shell would); returns (exit, text)."""
    import pty
    master, slave = pty.openpty()
    p = subprocess.Popen(cmd, stdout=slave, stderr=subprocess.PIPE)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the terminal closed: every writer exited
            break
        if not data:
            break
        chunks.append(data)
    p.wait(timeout=timeout)
    os.close(master)
    return p.returncode, b"".join(chunks).decode(errors="replace")


def write_sweep(ctx, name, text):
    path = os.path.join(ctx.work, name + ".yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def sweep_cmd(ctx, *args):
    return [os.path.join(ctx.bin, "mrvs_sweep")] + list(args)


SWEEP_SMALL = """base: {base}
set:
  duration_sec: 1.0
  pipeline.retry_interval_sec: 2.0
grid:
  camera.noise_stddev: [0, 3]
  controller.type: [multirate_feedforward_repetitive, single_rate]
repeats:
  seeds: [1, 2]
"""


def sweep_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def check_sweep_files(out):
    """Every file in the sweep folder `out` is named by the table of scripts/plot/run_folder.json: a file of
    the sweep folder ("sweep" section, "{part}" standing for any text), or in a point's folder what it holds
    beside its run's files, or a run's file (the points' folders are run folders)."""
    table = json.load(open("scripts/plot/run_folder.json"))

    def pattern(name):
        return re.compile(re.sub(r"\\\{[a-z_]+\\\}", ".*", re.escape(name)) + "$")
    folder = [pattern(e["name"]) for e in table["sweep"]["folder"]]
    points = next(e["name"] for e in table["sweep"]["folder"] if e["key"] == "points")
    run = {e["name"] for e in table["run"]}
    in_point = run | {e["name"] for e in table["sweep"]["point"]}
    linear = next(e["name"] for e in table["run"] if e["key"] == "linear")  # itself a run folder
    for d, dirs, files in os.walk(out):
        for n in dirs + files:
            rel = os.path.relpath(os.path.join(d, n), out).split(os.sep)
            if rel[0] == points and len(rel) > 2:
                inner = rel[2:]
                named = (len(inner) == 1 and inner[0] in in_point) or (len(inner) == 2 and inner[0] == linear
                                                                       and inner[1] in run)
            else:
                named = rel[0] == points or any(p.match("/".join(rel)) for p in folder)
            check(named, f"{out}: {'/'.join(rel)} is not in the sweep folder's table (scripts/plot/run_folder.json)")


@case
def sweep(ctx):
    # mrvs_sweep run on one machine: 8 points (a 2 x 2 grid x 2 seeds) two at a time; sweep.csv against
    # each point's own summary.json; a resumed sweep skips finished points; a failed point is recorded and
    # the sweep goes on (exit 1, listed at the end); a bad point is refused before anything runs.
    base = os.path.abspath("config/default.yaml")
    spec = write_sweep(ctx, "sweep_small", SWEEP_SMALL.format(base=base))
    out = ctx.out("sweep_small")
    r = subprocess.run(sweep_cmd(ctx, "run", spec, "--out", out, "--jobs", "2"), capture_output=True, text=True,
                       timeout=600)
    print(r.stdout, r.stderr)
    check(r.returncode == 0, f"mrvs_sweep run: exit {r.returncode}")
    # SWEEP_SMALL: a 2 x 2 grid (noise 0, 3; two controllers) times 2 seeds, 8 points, each run once.
    check("8 points: 8 done, 0 failed" in r.stdout, "no final count")
    check(len([l for l in r.stdout.splitlines() if " done in " in l]) == 8, "not one line per finished point")
    plan = json.load(open(os.path.join(out, "sweep.json")))
    check(plan["swept_keys"] == ["camera.noise_stddev", "controller.type", "seed"], f"keys {plan['swept_keys']}")
    rows = sweep_rows(os.path.join(out, "sweep.csv"))
    check(len(rows) == 8, f"{len(rows)} rows")
    names = [p["name"] for p in plan["points"]]
    check(len(set(names)) == 8 and all(n.startswith(f"p{i:03d}-") for i, n in enumerate(names)), f"names {names}")
    combos = set()
    for row, p in zip(rows, plan["points"]):
        check(row["point"] == p["name"] and row["status"] == "done", f"row {row['point']}: {row['status']}")
        pdir = os.path.join(out, "points", p["name"])
        s = summary(pdir)
        # The point ran what its values say: its resolved scenario holds them.
        sc = open(os.path.join(pdir, "scenario.yaml")).read()
        check(f"  noise_stddev: {row['camera.noise_stddev']}\n" in sc and f"\nseed: {row['seed']}\n" in sc
              and f'  type: "{row["controller.type"]}"' in sc, f"{p['name']}: scenario.yaml lacks its values")
        check(s["controller"] == row["controller.type"], f"{p['name']} ran {s['controller']}")
        for col, value in (("steady_rms_m", s["errors"]["steady_rms_m"]), ("frames_valid", s["frames_valid"]),
                           ("linear_steady_rms_m", s["linear"]["steady_rms_m"]),
                           ("steady_rms_vs_linear", s["steady_rms_vs_linear"])):
            check(float(row[col]) == float(value), f"{p['name']}: {col} {row[col]} vs summary {value}")
        check(not os.path.exists(os.path.join(pdir, "camera.mp4")), "videos are off by default in a sweep")
        combos.add((row["camera.noise_stddev"], row["controller.type"], row["seed"]))
    check(len(combos) == 8, "points repeat a combination")
    # The seed draws the image noise (and the background texture): two seeds with noise differ.
    by = {(r["camera.noise_stddev"], r["controller.type"], r["seed"]): r for r in rows}
    t = "single_rate"
    check(by[("3", t, "1")]["feature_error_rms_px"] != by[("3", t, "2")]["feature_error_rms_px"],
          "two seeds with noise gave the same feature error")
    figures = [f for f in os.listdir(out) if f.endswith((".png", ".svg"))]
    check("steady_rms_m_vs_camera_noise_stddev.svg" in figures, f"figures: {figures}")
    check(not any(f.endswith(".png") for f in figures), f"PNG figures beside the SVG ones: {figures}")
    # The figure: well-formed, a line per controller over the two noise levels, each with its seeds' band.
    import xml.etree.ElementTree as ET
    root = ET.parse(os.path.join(out, "steady_rms_m_vs_camera_noise_stddev.svg")).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    # Two controller types: two lines; two noise levels: two points each; two seeds: a band per line.
    lines = [p.get("points").split() for p in root.iter(ns + "polyline")]
    bands = list(root.iter(ns + "polygon"))
    check(len(lines) == 2 and all(len(l) == 2 for l in lines) and len(bands) == 2,
          f"the sweep's figure: {len(lines)} lines of {[len(l) for l in lines]} points, {len(bands)} bands")
    check(os.path.exists(os.path.join(out, "sweep.html")), "no sweep.html")
    sweep_html = open(os.path.join(out, "sweep.html"), encoding="utf-8").read()
    for n in names:
        check(f'href="points/{n}/report.html"' in sweep_html, f"sweep.html does not link {n}'s report")
    # Its header counts what collect found: every point done here.
    check(f"{len(names)} done" in sweep_html and "not done" not in sweep_html,
          "sweep.html's header does not count the points done")
    check_page(os.path.join(out, "sweep.html"))

    # Resumed: nothing to run.
    r = subprocess.run(sweep_cmd(ctx, "run", spec, "--out", out), capture_output=True, text=True, timeout=600)
    check(r.returncode == 0 and "8 already done" in r.stdout, f"resume: {r.returncode} {r.stdout}")
    check(" done in " not in r.stdout, "a finished point was run again")
    # --force runs every point again, here on a terminal: one line updated in place, no line per point.
    rc, text = run_on_terminal(sweep_cmd(ctx, "run", spec, "--out", out, "--force", "--jobs", "2"))
    check(rc == 0, f"--force: exit {rc}")
    check("already done" not in text and " done in " not in text, "--force skipped points, or printed a line each")
    check("\r\033[Kmrvs_sweep: 8/8 done, 0 failed, 0 running" in text and " ETA " in text,
          f"no progress line on the terminal: {text[-300:]!r}")

    # One point fails at run time: its camera process crashes (the binaries run from a copy whose
    # mrvs_camera exits 1 for that point's folder; a camera per point). It is recorded, the others stay, exit 1.
    import tempfile
    bin_copy = tempfile.mkdtemp(prefix="mrvs_sweep_bin_")
    try:
        for b in ("mrvs_sweep", "mrvs_run", "mrvs_controller", "mrvs_camera"):
            shutil.copy2(os.path.join(ctx.bin, b), os.path.join(bin_copy, b + ("_real" if b == "mrvs_camera" else "")))
        with open(os.path.join(bin_copy, "mrvs_camera"), "w") as f:
            f.write(f"""#!/bin/sh
case "$*" in *{names[5]}*) echo "mrvs_camera: error: crashed on purpose" >&2; exit 1;; esac
exec "$(dirname "$0")/mrvs_camera_real" "$@"
""")
        os.chmod(os.path.join(bin_copy, "mrvs_camera"), 0o755)
        broken = os.path.join(out, "points", names[5])
        os.remove(os.path.join(broken, "summary.json"))
        r = subprocess.run([os.path.join(bin_copy, "mrvs_sweep"), "run", spec, "--out", out, "--camera-per-point"],
                           capture_output=True, text=True, timeout=600)
    finally:
        shutil.rmtree(bin_copy, ignore_errors=True)
    print(r.stdout, r.stderr)
    check(r.returncode == 1, f"a failed point: exit {r.returncode}")
    last = r.stdout.strip().splitlines()[-1]
    check(last.startswith(f"  failed: {names[5]}: ") and "mrvs_camera exit 1: crashed on purpose" in last,
          f"last line: {last}")
    rows = sweep_rows(os.path.join(out, "sweep.csv"))
    check(rows[5]["status"] == "failed" and "crashed on purpose" in rows[5]["error"],
          f"row 5: {rows[5]['status']} {rows[5]['error']}")
    check(rows[5]["steady_rms_m"] == "", "a failed point has figures")
    check(all(r["status"] == "done" for i, r in enumerate(rows) if i != 5), "other points lost")
    st = subprocess.run(sweep_cmd(ctx, "status", out), capture_output=True, text=True, timeout=60)
    check(st.returncode == 1 and "7 done, 1 failed" in st.stdout, f"status: {st.returncode} {st.stdout}")

    # Bad points are refused before anything runs: exit 2, one line naming the point, key, value and rule.
    # The grid [0, 3, 99] x 2 controllers x 2 seeds varies the first key slowest, so points 0-7 are the good
    # ones and p008 is the first with 99; [0, 64] is the loader's range for camera.noise_stddev.
    bad = write_sweep(ctx, "sweep_bad", SWEEP_SMALL.format(base=base).replace("[0, 3]", "[0, 3, 99]"))
    bad_out = ctx.out("sweep_bad")
    r = subprocess.run(sweep_cmd(ctx, "run", bad, "--out", bad_out), capture_output=True, text=True, timeout=60)
    check(r.returncode == 2, f"bad point: exit {r.returncode}")
    err = r.stderr.strip()
    check(len(err.splitlines()) == 1 and "point p008-" in err and "camera.noise_stddev = 99 must lie in [0, 64]" in err,
          f"bad point message: {err}")
    check(not os.path.exists(os.path.join(bad_out, "points")), "a point was made before all were validated")
    for text, needle in (("base: /nonexistent.yaml\n", "no such file"),
                         (SWEEP_SMALL.format(base=base) + "zip:\n  seed: [1]\n", "set or swept twice"),
                         (SWEEP_SMALL.format(base=base) + "colour: red\n", "colour is not a known key"),
                         ("base: " + base + "\nzip:\n  seed: [1, 2]\n  duration_sec: [1]\n", "zip lists go together")):
        path = write_sweep(ctx, "sweep_bad2", text)
        r = subprocess.run(sweep_cmd(ctx, "run", path, "--out", bad_out), capture_output=True, text=True, timeout=60)
        check(r.returncode == 2 and needle in r.stderr and len(r.stderr.strip().splitlines()) == 1,
              f"{needle}: exit {r.returncode}: {r.stderr}")
    r = subprocess.run(sweep_cmd(ctx, "collect", ctx.work), capture_output=True, text=True, timeout=60)
    check(r.returncode == 2 and "not a sweep folder" in r.stderr, f"collect of a non-sweep: {r.stderr}")
    check_sweep_files(out)


def start_sweep(ctx, spec, out, jobs):
    """Starts mrvs_sweep run in the background; returns it and its first "done in" line, once there is one."""
    p = subprocess.Popen(sweep_cmd(ctx, "run", spec, "--out", out, "--jobs", str(jobs)), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    first = None
    while time.monotonic() < deadline and first is None:
        line = p.stdout.readline()
        if " done in " in line:
            first = line
    check(first is not None, "no point finished")
    return p, first


@case
def sweep_camera_workers(ctx):
    # The local pool keeps a camera process per slot for all its points (mrvs_camera worker): each point's
    # files are byte for byte those of a camera per point; each point's summary holds its camera's CPU
    # seconds; a worker killed in the middle of the sweep is started again, and only the point it served
    # can fail (by its controller's timeout, naming the camera).
    base = os.path.abspath("config/default.yaml")
    text = """base: {base}
set:
  duration_sec: {sec}
  pipeline.retry_interval_sec: 2.0
  pipeline.peer_timeout_sec: 1.0
grid:
  camera.noise_stddev: [0, 3]
  controller.type: [multirate_feedforward_repetitive, single_rate]
"""
    spec = write_sweep(ctx, "sweep_workers", text.format(base=base, sec=1.0))
    warm, cold = ctx.out("sweep_warm"), ctx.out("sweep_cold")
    for out, extra in ((warm, []), (cold, ["--camera-per-point"])):
        r = subprocess.run(sweep_cmd(ctx, "run", spec, "--out", out, "--jobs", "2", *extra), capture_output=True,
                           text=True, timeout=600)
        print(r.stdout, r.stderr)
        check(r.returncode == 0 and "4 points: 4 done, 0 failed" in r.stdout, f"{out}: exit {r.returncode}")
    logs = os.path.join(warm, "camera_workers")
    served = [l.split() for f in sorted(os.listdir(logs)) for l in open(os.path.join(logs, f)).read().splitlines()]
    check(sorted(os.listdir(logs)) == ["slot0.log", "slot1.log"], f"worker logs {os.listdir(logs)}")
    check(len(served) == 4 and all(l[0] == "done" and l[2] == "ok" for l in served), f"workers served {served}")
    check(not os.path.exists(os.path.join(cold, "camera_workers")), "--camera-per-point started workers")
    plan = json.load(open(os.path.join(warm, "sweep.json")))
    for p in plan["points"]:
        a, b = os.path.join(warm, "points", p["name"]), os.path.join(cold, "points", p["name"])
        same_files(a, b, ["errors.csv", "frames.csv"])  # a worker's run is the run of a camera of its own
        s = summary(a)
        check(s["run_id"] in {l[1] for l in served}, f"{p['name']}: run {s['run_id']} was not a worker's")
        check(s["camera"]["frames_rendered"] == s["frames_total"], f"{p['name']}: camera report {s['camera']}")
        # The worker's share of this run: some CPU, less than the run's total (which includes it), and the
        # worker's peak resident memory, about 100 MB for a process with the renderer's libraries mapped
        # (a run of config/default.yaml); 10 MB fails a figure that is missing (0) or in another unit (GB).
        cam = s["resources"]["camera"]
        check(0 < cam["cpu_sec"] < s["resources"]["total_cpu_sec"] and cam["peak_rss_mb"] > 10,
              f"{p['name']}: camera resources {cam}")
    speed = {"realtime_factor", "wall_sec"}
    for ra, rb in zip(sweep_rows(os.path.join(warm, "sweep.csv")), sweep_rows(os.path.join(cold, "sweep.csv"))):
        for col in ra:
            check(col in speed or ra[col] == rb[col], f"{ra['point']}: {col} {ra[col]} vs {rb[col]}")

    # A worker killed (SIGKILL) while it serves: started again; the sweep goes on.
    spec = write_sweep(ctx, "sweep_workers_kill", text.format(base=base, sec=3.0))
    out = ctx.out("sweep_workers_kill")
    p, first = start_sweep(ctx, spec, out, 1)
    # This sweep's worker (the pool's child; other tests' sweeps may run beside this one).
    workers = [int(x) for x in subprocess.run(["pgrep", "-P", str(p.pid), "-f", "mrvs_camera worker"],
                                              capture_output=True, text=True).stdout.split()]
    check(len(workers) == 1, f"camera workers {workers}")
    os.kill(workers[0], signal.SIGKILL)
    stdout, stderr = p.communicate(timeout=300)
    print(first + stdout, stderr)
    check("mrvs_sweep: the camera worker of slot 0 killed by SIGKILL; starting another" in stderr,
          f"no line on the restarted worker: {stderr}")
    rows = sweep_rows(os.path.join(out, "sweep.csv"))
    failed = [r for r in rows if r["status"] != "done"]
    # The kill lands while the worker serves point 1 (that point fails) or between two points (none fails):
    # at most one failed point, and the exit code says which (1 with a failed point, else 0).
    check(len(failed) <= 1, f"{len(failed)} points failed: {failed}")
    check(p.returncode == (1 if failed else 0), f"exit {p.returncode} with {len(failed)} failed points")
    for r in failed:
        check(r["point"] == rows[1]["point"] and "camera" in r["error"], f"failed {r['point']}: {r['error']}")
    check(rows[0]["status"] == rows[2]["status"] == rows[3]["status"] == "done", "the restarted worker served nothing")
    logs = sorted(os.listdir(os.path.join(out, "camera_workers")))
    check(logs == ["slot0-2.log", "slot0.log"], f"worker logs {logs}: each worker keeps its own")
    check(" ok " in open(os.path.join(out, "camera_workers", "slot0-2.log")).read(), "the second worker's log")
    for folder in (warm, cold, out):
        check_sweep_files(folder)


@case
def sweep_interrupted(ctx):
    # SIGINT stops the pool cleanly: finished points stay complete, running ones end as interrupted (their
    # files finalised), and the same command later runs only what is left.
    base = os.path.abspath("config/default.yaml")
    spec = write_sweep(ctx, "sweep_int", SWEEP_SMALL.format(base=base).replace("duration_sec: 1.0", "duration_sec: 3.0"))
    out = ctx.out("sweep_int")
    p, first = start_sweep(ctx, spec, out, 2)
    p.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    stdout, stderr = p.communicate(timeout=60)
    print(first + stdout, stderr)
    # A running point's processes stop at their next frame; the longest the launcher lets one take is the
    # peer timeout (3 s by default) + grace::kFinishAfterPeerSec (2 s) before SIGTERM and grace::kTermToKillSec
    # (5 s) more before SIGKILL: 10 s. 20 s is twice that, and fails a pool that waits out run-point's
    # grace::kRunCommandSec (60 s).
    check(time.monotonic() - t0 < 20, "the pool took long to stop")
    check(p.returncode == 130, f"exit {p.returncode} after SIGINT")  # 128 + SIGINT, LocalPool::Run
    check("stopped (SIGINT)" in stdout and "run the same command to go on" in stdout, "no clear stop line")
    plan = json.load(open(os.path.join(out, "sweep.json")))
    done = [q["name"] for q in plan["points"] if os.path.exists(os.path.join(out, "points", q["name"], "summary.json"))
            and summary(os.path.join(out, "points", q["name"])).get("complete")]
    # At least the point whose "done in" line start_sweep waited for; not all 8: the SIGINT came as the first
    # one finished, with most points not started.
    check(1 <= len(done) < 8, f"{len(done)} points complete after the stop")
    for q in plan["points"]:
        pdir = os.path.join(out, "points", q["name"])
        if os.path.exists(os.path.join(pdir, "errors.csv")):
            assert_whole_rows(os.path.join(pdir, "errors.csv"))
    r = subprocess.run(sweep_cmd(ctx, "run", spec, "--out", out, "--jobs", "2"), capture_output=True, text=True,
                       timeout=600)
    print(r.stdout, r.stderr)
    check(r.returncode == 0, f"resumed sweep: exit {r.returncode}")
    check(f"{len(done)} already done" in r.stdout, "the resumed sweep did not skip the finished points")
    check(len([l for l in r.stdout.splitlines() if " done in " in l]) == 8 - len(done), "points run twice or not at all")
    rows = sweep_rows(os.path.join(out, "sweep.csv"))
    check(all(r["status"] == "done" for r in rows), "not every point done after the resume")


@case
def sweep_slurm(ctx):
    # The Slurm backend on a real one-node cluster (tests/slurm/cluster.sh: slurmctld, slurmd and munged of
    # Debian's slurm-wlm and munge, inside this test's network namespace): a 6-point sweep submitted with
    # sbatch as one job array, followed with `status`, gathered with `collect`; its sweep.csv equals the
    # local backend's in every deterministic column.
    import tempfile
    base = os.path.abspath("config/default.yaml")
    spec = write_sweep(ctx, "sweep_slurm", f"""base: {base}
set:
  duration_sec: 1.0
  pipeline.retry_interval_sec: 2.0
grid:
  controller.type: [multirate_feedforward_repetitive, multirate_feedback_repetitive, single_rate]
  camera.noise_stddev: [0, 2]
""")
    # Without sbatch: one line naming the package.
    r = subprocess.run(sweep_cmd(ctx, "run", spec, "--out", ctx.out("sweep_nosbatch"), "--backend", "slurm"),
                       capture_output=True, text=True, timeout=60, env=dict(os.environ, PATH="/nonexistent"))
    check(r.returncode == 2 and "sbatch" in r.stderr and "slurm-client" in r.stderr, f"no sbatch: {r.stderr}")
    local = ctx.out("sweep_local")
    r = subprocess.run(sweep_cmd(ctx, "run", spec, "--out", local, "--jobs", "2"), capture_output=True, text=True,
                       timeout=600)
    check(r.returncode == 0, f"local sweep: exit {r.returncode}: {r.stdout} {r.stderr}")
    state = tempfile.mkdtemp(prefix="mrvs_slurm_")  # munged needs every folder above its own searchable
    os.chmod(state, 0o755)
    cluster = os.path.abspath("tests/slurm/cluster.sh")
    try:
        r = subprocess.run(["bash", cluster, "start", state], capture_output=True, text=True, timeout=120)
        check(r.returncode == 0, f"cluster start: {r.stdout} {r.stderr}")
        env = dict(os.environ, SLURM_CONF=os.path.join(state, "slurm.conf"))
        out = ctx.out("sweep_slurm")
        r = subprocess.run(sweep_cmd(ctx, "run", spec, "--out", out, "--backend", "slurm", "--max-parallel", "2",
                                     "--time", "10"), capture_output=True, text=True, timeout=120, env=env)
        print(r.stdout, r.stderr)
        check(r.returncode == 0 and "submitted 6 points as Slurm job" in r.stdout, f"submit: exit {r.returncode}")
        job = open(os.path.join(out, "slurm", "job_id")).read().strip()
        script = open(os.path.join(out, "slurm", "array.sbatch")).read()
        # 6 points (3 controllers x 2 noise levels): tasks 0-5, at most --max-parallel 2 at once, --time 10.
        check("#SBATCH --array=0-5%2" in script and "#SBATCH --time=10" in script, f"array.sbatch:\n{script}")
        deadline = time.monotonic() + 400
        while True:
            st = subprocess.run(sweep_cmd(ctx, "status", out), capture_output=True, text=True, timeout=60, env=env)
            print(st.stdout.strip())
            check(f"Slurm job {job}:" in st.stdout, "status does not follow the job")
            if "6 done" in st.stdout and "finished" in st.stdout:
                break
            check(" 0 failed" in st.stdout, f"a point failed under Slurm: {st.stdout}")
            check(time.monotonic() < deadline, "the Slurm sweep did not finish in time")
            time.sleep(3)
        r = subprocess.run(sweep_cmd(ctx, "collect", out), capture_output=True, text=True, timeout=300, env=env)
        check(r.returncode == 0, f"collect: exit {r.returncode}: {r.stdout} {r.stderr}")
        hosts = {json.load(open(os.path.join(out, "points", n, "point.json")))["host"]
                 for n in os.listdir(os.path.join(out, "points"))}
        print("ran on", hosts)
    finally:
        subprocess.run(["bash", cluster, "stop", state], capture_output=True, text=True, timeout=120)
        shutil.rmtree(state, ignore_errors=True)
    a, b = sweep_rows(os.path.join(local, "sweep.csv")), sweep_rows(os.path.join(out, "sweep.csv"))
    check(len(a) == len(b) == 6, f"{len(a)} and {len(b)} rows")  # one per point
    plan = json.load(open(os.path.join(out, "sweep.json")))
    speed = {"realtime_factor", "wall_sec"}
    compared = 0
    for ra, rb in zip(a, b):
        for col in ra:
            if col in speed:
                continue
            check(ra[col] == rb[col], f"{ra['point']}: {col} is {ra[col]} locally, {rb[col]} under Slurm")
            compared += 1
    check(all(r["status"] == "done" for r in b), "not every point done under Slurm")
    check_sweep_files(out)
    print(f"{compared} cells equal; speed columns {sorted(speed)} aside; metrics {plan['metrics']}")


@case
def camera_killed(ctx):
    out = ctx.out("camera_killed")
    cmd = ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=600", "output.plots=false",
                                                        "pipeline.peer_timeout_sec=2.0"])
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # Wait until frames are being logged, then kill the camera process hard.
    wait_for_frames(out)
    cams = process_of("mrvs_camera serve", out)
    check(len(cams) == 1, f"found {len(cams)} camera processes")
    os.kill(cams[0], signal.SIGKILL)
    t_kill = time.monotonic()
    stdout, stderr = p.communicate(timeout=60)
    stopped_after = time.monotonic() - t_kill
    print(stdout)
    print(stderr, file=sys.stderr)
    # A failure while running is a RunError: exit 1 (not 2, a usage error; nor a signal's death).
    check(p.returncode == 1, f"mrvs_run exit {p.returncode} after the camera was killed, expected 1")
    # The controller gives up pipeline.peer_timeout_sec (2.0 s, set above) after its last request, then
    # waits grace::kCameraDoneSec (3 s) for the dead camera's DONE: 5.0 s; 2.0 s more for mrvs_run's end
    # after it (the merged summary, the page). Measured: 5.1 s.
    check(stopped_after <= 5.0 + 2.0, f"stopped {stopped_after:.1f} s after the kill")
    s = summary(out)
    print(f"controller stopped {stopped_after:.2f} s after the kill: {s['error']}")
    check(not s["complete"], "summary not marked incomplete")
    check("camera did not answer frame" in s["error"], f"unclear error: {s['error']}")
    check("mrvs_controller: error: the camera did not answer frame" in stderr, f"no clear error line: {stderr}")
    # wait_for_frames saw more than 2000 bytes of frames.csv (about 5 of its rows; it is flushed at every
    # 25th frame, RunLogger::EndFrame): frames were logged before the kill, and 10 asks only for that.
    err_rows, frame_rows = assert_logs_parse(out, frames_min=10)
    # Logs complete up to the last frame: one errors.csv row per arm step of every logged frame (40 arm steps
    # of h = 1 ms per Ty = 40 ms in config/default.yaml), and exactly the frames the summary counts.
    check(len(err_rows) == 40 * s["frames_done"], f"{len(err_rows)} error rows for {s['frames_done']} frames")
    check(len(frame_rows) == s["frames_done"], f"{len(frame_rows)} frame rows, summary says {s['frames_done']}")
    codec, n = video_frames(os.path.join(out, "world.mp4"))
    check(n == s["frames_done"], f"world.mp4 has {n} frames for {s['frames_done']} frames done")


def run_id_of(out):
    """The run id mrvs_run gave the controller writing into `out` (from its command line)."""
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        for pid in pids_of("mrvs_controller"):
            try:
                argv = open(f"/proc/{pid}/cmdline").read().split("\0")
            except OSError:
                continue
            if "--out" in argv and argv[argv.index("--out") + 1] == out and "--run-id" in argv:
                return argv[argv.index("--run-id") + 1]
        time.sleep(0.02)
    raise Failure(f"no mrvs_controller writing {out}")


def same_files(a, b, names):
    for f in names:
        check(open(os.path.join(a, f), "rb").read() == open(os.path.join(b, f), "rb").read(),
              f"{f} differs between {a} and {b}")


@case
def rogue_peer(ctx):
    # A hostile peer on the run's own channels (tests/e2e/rogue_peer.cc): junk, wrong types, truncated
    # messages, hostile string lengths, messages naming another run (a STOP among them), unsound capture
    # requests, and unsound feature answers racing the real camera's. The run completes with results
    # byte-identical to a clean run; every kind is counted by the process it reaches.
    sets = ["duration_sec=3.0", "output.plots=false"]
    clean = ctx.out("rogue_clean")
    ctx.run("config/default.yaml", clean, sets=sets)
    out = ctx.out("rogue")
    cmd = ctx.run_cmd("config/default.yaml", out, sets=sets, extra=["--lcm-url", LCM_URL, "--realtime"])
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    run_id = run_id_of(out)
    time.sleep(0.3)
    # 2 s of 300 messages a second, within the paced 3 s run.
    rogue = subprocess.run([os.path.join(ctx.tools, "rogue_peer"), LCM_URL, run_id, "2.0", "300"],
                           capture_output=True, text=True, timeout=30)
    check(rogue.returncode == 0, f"rogue_peer failed: {rogue.stderr}")
    sent = json.loads(rogue.stdout)
    stdout, stderr = p.communicate(timeout=60)
    print(stdout)
    print("rogue sent:", sent)
    check(p.returncode == 0, f"mrvs_run failed with a rogue peer on the bus: {stderr}")
    s = summary(out)
    check(s["complete"] and s["frames_valid"] == s["frames_total"], "run incomplete or frames invalid")
    same_files(clean, out, ("errors.csv", "frames.csv", "camera.mp4", "world.mp4"))
    cam = s["camera"]
    print(f"controller: bad {s['bad_messages']} {s['bad_messages_by_channel']}, foreign {s['foreign_messages']}, "
          f"unsound answers {s['unsound_answers']}; camera: bad {cam['bad_messages']} {cam['bad_messages_by_channel']}, "
          f"foreign {cam['foreign_messages']}, unsound requests {cam['unsound_requests']}")
    # Each process subscribes two of the three channels the undecodable kinds go to (camera: capture +
    # control; controller: feature + control): it counts some, and never more than were sent.
    undecodable = sum(sent.get(k, 0) for k in ("random_bytes", "wrong_type", "truncated", "string_length_0",
                                               "string_length_int32_min"))
    for who, n in (("controller", s["bad_messages"]), ("camera", cam["bad_messages"])):
        check(0 < n <= undecodable, f"{who} counted {n} bad messages of {undecodable} sent")
    check(s["foreign_messages"] > 0 and cam["foreign_messages"] > 0, "messages of another run not counted")
    check(0 < cam["unsound_requests"] <= sent["unsound_request"],
          f"camera counted {cam['unsound_requests']} unsound requests of {sent['unsound_request']}")
    check(cam["frames_rendered"] == s["frames_total"], f"camera rendered {cam['frames_rendered']} frames")
    check(s["unsound_answers"] > 0 and s["unsound_frames"] == 0,
          f"unsound answers {s['unsound_answers']}, frames made invalid {s['unsound_frames']}")
    check("foreign messages" in stdout and "bad messages" in stdout, "the summary does not show the counts")


# A re-request interval of 2 s (0.25 s by default): four runs at once are 8 processes and 8 encoders on
# this machine's 2 cores, and a frame slowed down by them is not what "no re-request" is about; an answer
# that another run took or that got lost would still show, as it does at any interval.
ISOLATION_SETS = ["duration_sec=2.0", "output.plots=false", "pipeline.retry_interval_sec=2.0"]


@case
def isolation(ctx):
    # Four runs started together on one URL, two of them of the same scenario, never cross: each gives
    # errors.csv, frames.csv and camera.mp4 byte-identical to its scenario run alone, with no re-request.
    configs = ["config/default.yaml", "config/default.yaml", "config/paper_fig9_single_rate.yaml",
               "config/paper_fig9_feedback.yaml"]
    alone = {}
    for c in sorted(set(configs)):
        out = ctx.out("alone_" + os.path.basename(c)[:-5])
        ctx.run(c, out, sets=ISOLATION_SETS, extra=["--lcm-url", LCM_URL])
        alone[c] = out
    procs = []
    for k, c in enumerate(configs):
        out = ctx.out(f"together_{k}")
        cmd = ctx.run_cmd(c, out, sets=ISOLATION_SETS, extra=["--lcm-url", LCM_URL])
        procs.append((c, out, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
    for c, out, p in procs:
        stdout, stderr = p.communicate(timeout=300)
        check(p.returncode == 0, f"{c} into {out}: exit {p.returncode}: {stderr}")
    for c, out, _ in procs:
        s = summary(out)
        print(f"{out}: {c}, run {s['run_id']}, re-requests {s['frame_retries']}, foreign messages: controller "
              f"{s['foreign_messages']}, camera {s['camera']['foreign_messages']}, frames rendered "
              f"{s['camera']['frames_rendered']} for {s['frames_total']}")
        check(s["complete"], f"{out} incomplete")
        # No request asked twice (ISOLATION_SETS' 2 s re-request interval): so exactly one request and one
        # render per frame, as alone.
        check(s["frame_retries"] == 0, f"{out}: {s['frame_retries']} re-requests")
        check(s["camera"]["frames_rendered"] == s["frames_total"] == s["camera"]["requests"],
              f"{out}: {s['camera']['frames_rendered']} frames rendered for {s['camera']['requests']} requests")
        check(s["foreign_messages"] > 0 and s["camera"]["foreign_messages"] > 0,
              f"{out}: the other runs' traffic was not seen (were they concurrent?)")
        same_files(alone[c], out, ("errors.csv", "frames.csv", "camera.mp4"))
    check(len({summary(out)["run_id"] for _, out, _ in procs}) == 4, "two runs share a run id")  # one per run


@case
def replay_other_run(ctx):
    # Another run's LCM log, replayed onto the bus during a run with lcm-logplayer, changes nothing and is
    # counted as foreign by both processes.
    logged = ctx.out("replay_source")
    os.makedirs(logged, exist_ok=True)
    log = os.path.join(logged, "run.lcmlog")
    ctx.run("config/default.yaml", logged, sets=ISOLATION_SETS, extra=["--lcm-url", LCM_URL, "--lcm-log", log])
    alone = ctx.out("replay_alone")
    ctx.run("config/paper_fig9_single_rate.yaml", alone, sets=ISOLATION_SETS, extra=["--lcm-url", LCM_URL])
    out = ctx.out("replay_target")
    # The log lasts about half a second (the processes' start, then 50 lockstep frames; longer under a
    # sanitizer). It is played once the paced 2 s run is under way (its processes subscribed), at the speed
    # that spreads it over 1.2 s: every message of the log reaches the run while its loop runs (the player
    # plays the first at once, the rest at their offsets).
    src = summary(logged)
    log_span = src["command_phases"]["before_loop_sec"] + src["wall_sec"]  # at most: the log starts later
    # (lcm-logplayer -s: the speed factor, playback = span / speed.) The floor 0.05 keeps the factor positive
    # for a very short log, which it still plays within 1.2 s (a span under 0.06 s).
    speed = f"{max(log_span / 1.2, 0.05):.3f}"
    run = subprocess.Popen(ctx.run_cmd("config/paper_fig9_single_rate.yaml", out, sets=ISOLATION_SETS,
                                       extra=["--lcm-url", LCM_URL, "--realtime"]),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    player = None
    try:
        time.sleep(0.4)
        player = subprocess.Popen(["lcm-logplayer", "--lcm-url=" + LCM_URL, "-s", speed, log],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        stdout, stderr = run.communicate(timeout=300)
    finally:
        if run.poll() is None:
            run.kill()
        if player:
            player.kill()
            player.wait()
    sys.stdout.write(stdout)
    sys.stderr.write(stderr)
    check(run.returncode == 0, f"the run during the replay: exit {run.returncode}")
    s = summary(out)
    print(f"foreign messages during the replay: controller {s['foreign_messages']}, camera "
          f"{s['camera']['foreign_messages']}")
    check(s["complete"] and s["frame_retries"] == 0, "run incomplete or re-requests")
    check(s["foreign_messages"] > 0 and s["camera"]["foreign_messages"] > 0, "the replayed messages were not counted")
    same_files(alone, out, ("errors.csv", "frames.csv", "camera.mp4"))


class TwoHosts:
    """Two network namespaces, "hosts" A and B, made by the test inside its own namespace and joined by
    a veth pair with addresses of a private /30 that exist only inside them; multicast is routed over
    the veth, so LCM's udpm with ttl=1 crosses from one to the other and reaches no other interface."""
    ADDR = {"A": "10.213.7.1/30", "B": "10.213.7.2/30"}
    URL = "udpm://239.255.76.67:7667?ttl=1"

    def __init__(self):
        self.holders = {}
        mine = os.readlink("/proc/self/ns/net")
        for h in ("A", "B"):
            p = subprocess.Popen(["unshare", "--net", "sleep", "3600"])
            self.holders[h] = p
            deadline = time.monotonic() + 10
            while os.readlink(f"/proc/{p.pid}/ns/net") == mine:
                check(time.monotonic() < deadline, "unshare did not make a network namespace")
                time.sleep(0.01)
        self.sh("A", f"ip link add veth_a type veth peer name veth_b netns {self.holders['B'].pid}")
        for h, dev in (("A", "veth_a"), ("B", "veth_b")):
            self.sh(h, f"ip link set lo up && ip addr add {self.ADDR[h]} dev {dev} && ip link set {dev} up && "
                       f"ip route add 224.0.0.0/4 dev {dev}")

    def cmd(self, host, argv):
        return ["nsenter", f"--net=/proc/{self.holders[host].pid}/ns/net"] + list(argv)

    def sh(self, host, script):
        r = subprocess.run(self.cmd(host, ["sh", "-c", script]), capture_output=True, text=True)
        check(r.returncode == 0, f"host {host}: {script}: {r.stderr.strip()}")
        return r.stdout

    def links(self, host):
        return sorted(l.split(":")[1].strip().split("@")[0] for l in self.sh(host, "ip -o link").splitlines())

    def close(self):
        for p in self.holders.values():
            p.kill()
            p.wait()


@case
def lcm_receivers(ctx):
    # The processes read LCM's socket themselves (messaging/udpm_receiver.h); MRVS_LCM_RECEIVE=liblcm has
    # liblcm's receive thread do it. Both give byte-identical results, provenance says which was asked
    # for, and a camera server that receives through liblcm serves a controller that reads its own socket
    # (and the other way round): the wire is LCM's either way.
    sets = ["duration_sec=2.0", "output.plots=false"]
    own, lib = ctx.out("receive_socket"), ctx.out("receive_liblcm")
    ctx.run("config/default.yaml", own, sets=sets, extra=["--lcm-url", LCM_URL])
    ctx.run("config/default.yaml", lib, sets=sets, extra=["--lcm-url", LCM_URL], env={"MRVS_LCM_RECEIVE": "liblcm"})
    same_files(own, lib, ("errors.csv", "frames.csv", "camera.mp4", "world.mp4"))
    check("MRVS_LCM_RECEIVE" not in summary(own)["provenance"]["environment"], "provenance: the default named")
    check(summary(lib)["provenance"]["environment"].get("MRVS_LCM_RECEIVE") == "liblcm",
          f"provenance environment: {summary(lib)['provenance']['environment']}")
    for camera_receives, run_receives in (("liblcm", "socket"), ("socket", "liblcm")):
        cam_out = ctx.out(f"receive_server_{camera_receives}")
        camera = subprocess.Popen([os.path.join(ctx.bin, "mrvs_camera"), "serve", "--config", "config/default.yaml",
                                   "--lcm-url", LCM_URL, "--out", cam_out, "--once"] +
                                  sum((["--set", x] for x in sets), []),
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                  env={**os.environ, "MRVS_LCM_RECEIVE": camera_receives})
        try:
            out = ctx.out(f"receive_mixed_{run_receives}")
            ctx.run("config/default.yaml", out, sets=sets, extra=["--camera", "external", "--lcm-url", LCM_URL],
                    env={"MRVS_LCM_RECEIVE": run_receives})
            s = summary(out)
            check(s["complete"] and s["frame_retries"] == 0, f"{out}: complete {s['complete']}, "
                  f"re-requests {s['frame_retries']}")
            same_files(own, out, ("errors.csv", "frames.csv"))
            camera.communicate(timeout=30)
            check(camera.returncode == 0, f"camera server ({camera_receives}): exit {camera.returncode}")
        finally:
            if camera.poll() is None:
                camera.kill()
    bad = ctx.out("receive_bad")
    r, _ = ctx.run("config/default.yaml", bad, sets=sets, extra=["--lcm-url", LCM_URL], expect_rc=2,
                   env={"MRVS_LCM_RECEIVE": "thread"})
    check("MRVS_LCM_RECEIVE=thread: use socket (the default) or liblcm" in r.stderr, f"unclear error: {r.stderr}")


@case
def two_hosts(ctx):
    # The camera server on host A, the controller (mrvs_run --camera external) on host B: errors.csv and
    # frames.csv are byte-identical to the same scenario on one host, and the traffic went over the veth.
    net = TwoHosts()
    try:
        sets = ["duration_sec=2.0", "output.plots=false"]
        one = ctx.out("one_host")
        r = subprocess.run(net.cmd("A", ctx.run_cmd("config/default.yaml", one, sets=sets,
                                                    extra=["--lcm-url", net.URL])), capture_output=True, text=True)
        check(r.returncode == 0, f"one-host run failed: {r.stderr}")
        cam_out = ctx.out("host_a_camera")
        camera = subprocess.Popen(net.cmd("A", [os.path.join(ctx.bin, "mrvs_camera"), "serve", "--config",
                                                "config/default.yaml", "--set", sets[0], "--lcm-url", net.URL,
                                                "--once", "--out", cam_out]),
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out = ctx.out("host_b_controller")
        r = subprocess.run(net.cmd("B", ctx.run_cmd("config/default.yaml", out, sets=sets,
                                                    extra=["--camera", "external", "--lcm-url", net.URL])),
                           capture_output=True, text=True, timeout=120)
        print(r.stdout)
        check(r.returncode == 0, f"two-host run failed: {r.stderr}")
        cam_stdout, cam_stderr = camera.communicate(timeout=30)
        print(cam_stdout)
        check(camera.returncode == 0, f"camera server (--once) exit {camera.returncode}: {cam_stderr}")
        same_files(one, out, ("errors.csv", "frames.csv"))
        s = summary(out)
        run_dir = os.path.join(cam_out, s["run_id"])
        codec, n = video_frames(os.path.join(run_dir, "camera.mp4"))
        check(n == s["frames_total"], f"host A's camera.mp4 has {n} frames for {s['frames_total']}")
        same_files(one, run_dir, ("camera.mp4",))
        check(":" in s["camera"].get("camera_id", ""), f"no camera id (host:pid) in the summary: {s['camera']}")
        check(s["camera"]["frames_rendered"] == s["frames_total"], "the camera's DONE report did not arrive")
        check(not os.path.exists(os.path.join(out, "camera.mp4")), "a camera.mp4 on the controller's host")
        for h, dev in (("A", "veth_a"), ("B", "veth_b")):
            check(net.links(h) == sorted(["lo", dev]), f"host {h} has other interfaces: {net.links(h)}")
            # /proc/net/dev of a process in the namespace ("dev: rx_bytes rx_packets ...")
            stats = {l.split(":")[0].strip(): l.split(":")[1].split() for l in net.sh(h, "cat /proc/net/dev").splitlines()
                     if ":" in l}
            rx = int(stats[dev][1])
            # Over the veth each host gets at least a datagram per frame: A every capture request, B every answer.
            check(rx >= s["frames_total"], f"host {h} received {rx} packets over {dev}")
            print(f"host {h}: {rx} packets received over {dev}")
    finally:
        net.close()


@case
def external_camera(ctx):
    # One camera server, no --once: a controller of another camera-relevant scenario is refused with one
    # line naming both hashes and the differing keys; then a matching one runs; the server stays up for
    # it, and SIGINT stops it. Without a server, the controller gives up after peer_timeout_sec.
    sets = ["duration_sec=1.0", "output.plots=false", "output.video=false"]
    cam_out = ctx.out("external_camera_server")
    camera = subprocess.Popen([os.path.join(ctx.bin, "mrvs_camera"), "serve", "--config", "config/default.yaml",
                               "--lcm-url", LCM_URL, "--out", cam_out] + sum((["--set", x] for x in sets), []),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        bad = ctx.out("external_mismatch")
        r, _ = ctx.run("config/default.yaml", bad, sets=sets + ["camera.focal_px=900"],
                       extra=["--camera", "external", "--lcm-url", LCM_URL], expect_rc=1)
        line = [l for l in r.stderr.splitlines() if "mrvs_controller: error:" in l]
        check(len(line) == 1, f"expected one error line from the controller: {r.stderr}")
        # 800: config/default.yaml's focal_px, which the server was given; 900: this run's override.
        check("serves another scenario" in line[0] and "camera.focal_px = 800 (camera) vs 900 (here)" in line[0],
              f"unclear mismatch line: {line[0]}")
        check(line[0].count("camera hash") == 1 and " vs " in line[0], line[0])
        for k in range(2):  # the server serves one run after the other
            ok = ctx.out(f"external_ok_{k}")
            ctx.run("config/default.yaml", ok, sets=sets, extra=["--camera", "external", "--lcm-url", LCM_URL])
            s = summary(ok)
            check(s["complete"] and s["camera"]["frames_rendered"] == s["frames_total"], f"run {k} incomplete")
            check(os.path.exists(os.path.join(cam_out, s["run_id"], "camera_summary.json")),
                  "the server did not write the run's camera_summary.json")
        check(camera.poll() is None, "the camera server exited after a run (no --once)")
        camera.send_signal(signal.SIGINT)
        stdout, stderr = camera.communicate(timeout=10)
        print(stdout)
        check(camera.returncode == 0, f"camera server after SIGINT: exit {camera.returncode}: {stderr}")
        check("waiting for controllers" in stdout.splitlines()[0], f"no start-up line: {stdout}")
    finally:
        if camera.poll() is None:
            camera.kill()
    none = ctx.out("external_none")
    t0 = time.monotonic()
    r, _ = ctx.run("config/default.yaml", none, sets=sets + ["pipeline.peer_timeout_sec=1.0"],
                   extra=["--camera", "external", "--lcm-url", LCM_URL], expect_rc=1)
    waited = time.monotonic() - t0
    check("mrvs_controller: error: no camera answered on " + LCM_URL + " within 1.0 s" in r.stderr,
          f"unclear error: {r.stderr}")
    # The controller gives up after peer_timeout_sec = 1.0 s, with no start-up allowance for a camera that
    # runs elsewhere (mrvs_controller.cc: FindCamera(0.0)); the rest is the command's start and end. 10 s
    # leaves a loaded machine room and fails a controller that waits for the 10 s allowance of a camera of
    # its own (WaitForCamera) instead.
    check(waited < 10, f"gave up only after {waited:.1f} s")


@case
def sigint(ctx):
    out = ctx.out("sigint")
    cmd = ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=600", "output.plots=false"])
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_frames(out)
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=30)
    print(stdout)
    print(stderr, file=sys.stderr)
    # Interrupted is a RunError of mrvs_run's own (it handles SIGINT and says so): exit 1.
    check(p.returncode == 1, f"mrvs_run exit {p.returncode} after SIGINT, expected 1")
    check("interrupted" in stderr, f"no clear message: {stderr}")
    time.sleep(0.2)
    check(not process_of("mrvs_camera serve|mrvs_controller", out), "child processes still running after SIGINT")
    s = summary(out)
    check(not s["complete"], "summary not marked incomplete")
    assert_logs_parse(out, frames_min=10)  # some frames logged before the signal (as in camera_killed)
    check_stopped_videos(out, s)


def check_stopped_videos(out, s):
    """The videos of a run stopped by a signal, finalised: world.mp4 holds exactly the frames done (the
    controller draws each frame before counting it, and closing the video encodes every queued one);
    camera.mp4 those frames and possibly one more, the frame the camera answered as the controller stopped
    waiting for it (the camera encodes every frame it answers, lcm_link.h's lockstep asks for one at a time)."""
    done = s["frames_done"]
    for v, lo, hi in (("world.mp4", done, done), ("camera.mp4", done, done + 1)):
        codec, n = video_frames(os.path.join(out, v))
        check(codec == "h264" and lo <= n <= hi, f"{v}: {codec}, {n} frames for {done} done (expected {lo} to {hi})")


def assert_whole_rows(path):
    """Every line of a CSV ends with its newline and has the header's number of cells."""
    data = open(path, "rb").read()
    check(data.endswith(b"\n"), f"{path} ends mid-row")
    read_csv(path)


def wait_for_frames(out, min_bytes=2000, timeout=60):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not (os.path.exists(os.path.join(out, "frames.csv")) and
                                               os.path.getsize(os.path.join(out, "frames.csv")) > min_bytes):
        time.sleep(0.05)


def process_of(name, out):
    """PIDs of the processes matching `name` that write into `out`."""
    found = []
    for pid in pids_of(name):
        try:
            if f"--out {out}" in open(f"/proc/{pid}/cmdline").read().replace("\0", " "):
                found.append(pid)
        except OSError:  # it ended in between
            pass
    return found


@case
def folder_in_use(ctx):
    # Two commands on one output folder: the second is refused with one line naming the first, before it
    # removes or writes anything, and the first runs to its end with whole files. The same for two sweeps.
    out = ctx.out("folder_in_use")
    first = subprocess.Popen(ctx.run_cmd("config/default.yaml", out, sets=["output.plots=false"]),
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wait_for_frames(out)
    r = subprocess.run(ctx.run_cmd("config/default.yaml", out), capture_output=True, text=True, timeout=120)
    lines = r.stderr.strip().splitlines()
    check(r.returncode == 2, f"the second mrvs_run on {out}: exit {r.returncode}, expected 2 (refused)")
    check(len(lines) == 1 and lines[0].startswith(f"mrvs_run: error: {out} is in use by mrvs_run ")
          and f"(pid {first.pid})" in lines[0], f"not one line naming the holder: {r.stderr!r}")
    _, err = first.communicate(timeout=300)
    check(first.returncode == 0, f"the first run: exit {first.returncode}: {err}")
    s = summary(out)
    check(s["complete"], f"the first run's summary: {s.get('error')}")
    # Every row of the first run, and none of the second: 10 s at the 1 ms arm period from t = 0, 250 frames
    # of Ty = 40 ms.
    _, rows = read_csv(os.path.join(out, "errors.csv"))
    check(len(rows) == 10001, f"errors.csv: {len(rows)} rows, expected 10001")
    _, rows = read_csv(os.path.join(out, "frames.csv"))
    check(len(rows) == 250 == s["frames_done"], f"frames.csv: {len(rows)} rows, summary {s['frames_done']}")
    # Free again once the run has ended.
    ctx.run("config/default.yaml", out, sets=["duration_sec=1.0", "output.plots=false", "output.video=false"])

    spec = write_sweep(ctx, "folder_in_use", SWEEP_SMALL.format(base=os.path.abspath("config/default.yaml")))
    sdir = ctx.out("folder_in_use_sweep")
    p, _ = start_sweep(ctx, spec, sdir, jobs=1)
    r = subprocess.run(sweep_cmd(ctx, "run", spec, "--out", sdir, "--jobs", "1"), capture_output=True, text=True,
                       timeout=120)
    lines = r.stderr.strip().splitlines()
    check(r.returncode == 2, f"the second sweep on {sdir}: exit {r.returncode}, expected 2 (refused)")
    check(len(lines) == 1 and f"{sdir} is in use by mrvs_sweep run " in lines[0] and f"(pid {p.pid})" in lines[0],
          f"not one line naming the holder: {r.stderr!r}")
    _, err = p.communicate(timeout=600)
    check(p.returncode == 0, f"the first sweep: exit {p.returncode}: {err}")
    rows = sweep_rows(os.path.join(sdir, "sweep.csv"))
    check(len(rows) == 8 and all(row["status"] == "done" for row in rows),
          f"sweep.csv: {[(row['point'], row['status']) for row in rows]}")


@case
def page_odd_names(ctx):
    # A folder whose name is not UTF-8 still gets its page (the name shown with U+FFFD, links to the bytes on
    # disk); a page that cannot be written makes the command fail with the reason, not succeed without it.
    out = ctx.out("page_odd_\udcff\udcfe_name")  # the bytes 0xff 0xfe on disk
    r = subprocess.run(ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=1.0"]), capture_output=True,
                       text=True, errors="replace", timeout=300)  # the console shows the name as it is
    check(r.returncode == 0, f"exit {r.returncode}: {r.stderr}")
    page = os.path.join(out, "report.html")
    check(os.path.isfile(page), "no report.html in a folder whose name is not UTF-8")
    with open(page, encoding="utf-8") as f:  # strict: the page is UTF-8
        text = f.read()
    check("page_odd_\ufffd\ufffd_name" in text, "the folder's name is not shown with U+FFFD")
    svg_figure(os.path.join(out, "errors.svg"))  # well-formed, its title naming the scenario

    broken = ctx.out("page_broken_script")
    os.makedirs(broken)
    with open(os.path.join(broken, "report.py"), "w") as f:
        f.write("import sys\nsys.exit('report.py: cannot write the page: disk full')\n")
    out = ctx.out("page_fails")
    r, _ = ctx.run("config/default.yaml", out, sets=["duration_sec=1.0"], expect_rc=1, env={"MRVS_PLOT_DIR": broken})
    last = r.stderr.strip().splitlines()[-1]
    check(last.startswith("mrvs_run: error: the run is complete, its page is not: ") and "disk full" in last,
          f"unclear last line: {last}")
    check(summary(out)["complete"], "the run itself is complete")
    check(not os.path.exists(os.path.join(out, "report.html")), "a report.html that the script did not write")


def descendants(pid):
    """Every process below `pid` now (children, their children, ...)."""
    parent = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    parent[int(d)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):  # ended in between
                pass
    found, todo = [], [pid]
    while todo:
        of = todo.pop()
        kids = [c for c, pp in parent.items() if pp == of]
        found += kids
        todo += kids
    return found


def alive(pid):
    """Whether process `pid` still runs (a zombie, ended but not reaped yet, does not)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def gone(pattern, out, timeout=20):
    """Whether every process matching `pattern` that writes into `out` ends within `timeout` seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not process_of(pattern, out):
            return True
        time.sleep(0.05)
    return False


@case
def launcher_killed(ctx):
    # SIGKILL of mrvs_run: its processes end with it (each told by the kernel, SIGTERM), none goes on
    # writing into the folder; what they wrote says the run was cut off, and the folder is free again.
    out = ctx.out("launcher_killed")
    p = subprocess.Popen(ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=600"]),
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wait_for_frames(out, min_bytes=20000)
    check(process_of("mrvs_controller", out) and process_of("mrvs_camera", out), "the run's processes are not up")
    os.kill(p.pid, signal.SIGKILL)
    p.wait(timeout=10)
    # The controller stops at its next frame and the camera on the controller's STOP or its own SIGTERM;
    # both finalise their files first: the grace a launcher gives them (kTermToKillSec, 5 s) is ample.
    check(gone("mrvs_controller", out, timeout=5) and gone("mrvs_camera", out, timeout=5),
          f"processes outlive their launcher: {process_of('mrvs_controller', out) + process_of('mrvs_camera', out)}")
    s = summary(out)
    check(not s["complete"] and "SIGTERM" in s["error"], f"the controller's summary: complete {s['complete']}, "
          f"error {s['error']!r}")
    for f in ("errors.csv", "frames.csv", "timing.csv"):
        assert_whole_rows(os.path.join(out, f))
    _, n = video_frames(os.path.join(out, "camera.mp4"))
    check(n > 0, "camera.mp4 not finalised")
    ctx.run("config/default.yaml", out, sets=["duration_sec=1.0", "output.plots=false", "output.video=false"])

    # SIGKILL of mrvs_sweep: its points' processes and its camera workers end with it.
    spec = write_sweep(ctx, "launcher_killed", SWEEP_SMALL.format(base=os.path.abspath("config/default.yaml"))
                       .replace("duration_sec: 1.0", "duration_sec: 30.0"))
    sdir = ctx.out("launcher_killed_sweep")
    p = subprocess.Popen(sweep_cmd(ctx, "run", spec, "--out", sdir, "--jobs", "2"), stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    point = os.path.join(sdir, "points")
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not any(process_of("mrvs_controller", os.path.join(point, n))
                                                   for n in (os.listdir(point) if os.path.isdir(point) else [])):
        time.sleep(0.1)
    tree = descendants(p.pid)
    check(len(tree) >= 4, f"the sweep's processes are not up: {tree}")  # 2 points' run-point, mrvs_run, ...
    os.kill(p.pid, signal.SIGKILL)
    p.wait(timeout=10)
    # As above: each process's own end (SIGTERM, its files finalised) within the 5 s grace of a launcher.
    deadline = time.monotonic() + 5
    left = tree
    while left and time.monotonic() < deadline:
        time.sleep(0.05)
        left = [pid for pid in left if alive(pid)]
    check(not left, f"processes outlive the sweep: {left}")
    r = subprocess.run(sweep_cmd(ctx, "status", sdir), capture_output=True, text=True, timeout=60)
    check(r.returncode == 0, f"status after the kill: exit {r.returncode}: {r.stderr}")


@case
def controller_killed(ctx):
    # SIGKILL of the controller: its logs keep only whole rows, world.mp4 plays up to its last fragment,
    # the camera notices and finalises camera.mp4, and the launcher names who failed, how and why, and
    # writes the summary the controller could not.
    out = ctx.out("controller_killed")
    cmd = ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=600", "output.plots=false",
                                                        "pipeline.peer_timeout_sec=2.0"])
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_frames(out, min_bytes=20000)
    ctl = process_of("mrvs_controller", out)
    check(len(ctl) == 1, f"found {len(ctl)} controller processes")
    os.kill(ctl[0], signal.SIGKILL)
    stdout, stderr = p.communicate(timeout=60)
    print(stdout)
    print(stderr, file=sys.stderr)
    check(p.returncode == 1, f"mrvs_run exit {p.returncode} after the controller was killed")
    last = stderr.strip().splitlines()[-1]
    check(last.startswith("mrvs_run: error: mrvs_controller killed by SIGKILL; mrvs_camera exit 1: the controller "
                          "sent no capture request"), f"unclear last line (the first to fail comes first): {last}")
    for f in ("errors.csv", "frames.csv", "timing.csv"):
        assert_whole_rows(os.path.join(out, f))
    s = summary(out)
    _, frame_rows = read_csv(os.path.join(out, "frames.csv"))
    check(not s["complete"] and "SIGKILL" in s["error"], f"summary: complete {s['complete']}, error {s['error']}")
    check(s["frames_done"] == len(frame_rows), f"summary says {s['frames_done']} frames, frames.csv has {len(frame_rows)}")
    check("frames.csv" in s["files"] and "world.mp4" in s["files"], f"files: {s['files']}")
    _, n = video_frames(os.path.join(out, "world.mp4"))
    print(f"world.mp4: {n} frames readable of {len(frame_rows)} logged")
    # Either may be ahead of the other. frames.csv is flushed at every 25th frame (RunLogger::EndFrame), so a
    # kill loses the rows of up to the 24 frames since; world.mp4 loses only the frames still in its queues,
    # at most 22 (pipeline/run_logger.h), each frame's fragment being written whole once encoded
    # (io/video.h). 25 + 1 (the frame in progress at the kill) covers both.
    check(abs(n - len(frame_rows)) <= 25 + 1, f"world.mp4 has {n} readable frames for {len(frame_rows)} logged")
    _, n = video_frames(os.path.join(out, "camera.mp4"))
    check(n == s["camera"]["frames_rendered"], f"camera.mp4 has {n} frames, the camera rendered {s['camera']['frames_rendered']}")


@case
def sigterm(ctx):
    # SIGTERM to the launcher is named as itself, forwarded, and every file is finalised.
    out = ctx.out("sigterm")
    p = subprocess.Popen(ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=600", "output.plots=false"]),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_frames(out)
    p.send_signal(signal.SIGTERM)
    stdout, stderr = p.communicate(timeout=30)
    print(stdout)
    print(stderr, file=sys.stderr)
    check(p.returncode == 1, f"exit {p.returncode} after SIGTERM")
    check(stderr.strip().splitlines()[-1].startswith("mrvs_run: error: interrupted (SIGTERM)"),
          f"last line: {stderr.strip().splitlines()[-1]}")
    s = summary(out)
    check(not s["complete"] and "SIGTERM" in s["error"], f"summary error: {s['error']}")
    for f in ("errors.csv", "frames.csv"):
        assert_whole_rows(os.path.join(out, f))
    check_stopped_videos(out, s)


@case
def full_disk(ctx):
    # The output folder on a 2 MB file system that fills up during the run (a private mount namespace
    # and tmpfs made by the test): the run stops with exit 1 and one line naming the full disk; what was
    # written stays whole (CSV rows, playable videos). The files are copied out of the namespace to be read.
    out = ctx.out("full_disk")
    copy = ctx.out("full_disk_copy")
    os.makedirs(out)
    os.makedirs(copy)
    run = " ".join(f"'{a}'" for a in ctx.run_cmd("config/default.yaml", out, sets=["output.plots=false"]))
    script = (f"mount -t tmpfs -o size=2m tmpfs '{out}' && {{ {run} > '{copy}/stdout' 2> '{copy}/stderr'; "
              f"echo $? > '{copy}/rc'; cp -a '{out}/.' '{copy}/'; }}")
    r = subprocess.run(["unshare", "--mount", "sh", "-c", script], capture_output=True, text=True, timeout=300)
    check(r.returncode == 0, f"test set-up failed: {r.stderr}")
    rc = int(open(os.path.join(copy, "rc")).read())
    stderr = open(os.path.join(copy, "stderr")).read()
    print(open(os.path.join(copy, "stdout")).read())
    print(stderr, file=sys.stderr)
    check(rc == 1, f"exit {rc} on a full disk")
    last = stderr.strip().splitlines()[-1]
    check(last.startswith("mrvs_run: error: ") and "No space left on device" in last, f"last line: {last}")
    for f in ("errors.csv", "frames.csv", "timing.csv"):
        if os.path.exists(os.path.join(copy, f)):
            assert_whole_rows(os.path.join(copy, f))
    for v in ("camera.mp4", "world.mp4"):
        if os.path.exists(os.path.join(copy, v)) and os.path.getsize(os.path.join(copy, v)) > 0:
            video_frames(os.path.join(copy, v))  # readable (fragmented MP4), however far it got
    for j in ("summary.json", "camera_summary.json"):
        if os.path.exists(os.path.join(copy, j)):
            json.load(open(os.path.join(copy, j)))  # whole, or not there at all


@case
def unwritable_folder(ctx):
    # An output folder the user cannot write (the run as user nobody, the folder root's): one line that
    # names the file and the cause, exit 1. The binaries and the scenario are copied into a folder that
    # nobody can reach, wherever this tree lies.
    import tempfile
    top = tempfile.mkdtemp(prefix="mrvs_unwritable_", dir="/tmp")
    try:
        os.chmod(top, 0o755)
        os.makedirs(os.path.join(top, "bin"))
        for b in ("mrvs_run", "mrvs_camera", "mrvs_controller", "mrvs_analyze"):
            shutil.copy2(os.path.join(ctx.bin, b), os.path.join(top, "bin", b))
        shutil.copy2("config/default.yaml", os.path.join(top, "default.yaml"))
        out = os.path.join(top, "out")
        os.makedirs(out)
        os.chmod(out, 0o755)
        r = subprocess.run(["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups",
                            os.path.join(top, "bin", "mrvs_run"), "--config", "default.yaml", "--out", out,
                            "--set", "output.plots=false", "--set", "duration_sec=1.0"],
                           capture_output=True, text=True, timeout=120, cwd=top)
        print(r.stdout)
        print(r.stderr, file=sys.stderr)
        check(r.returncode == 1, f"exit {r.returncode}")
        last = r.stderr.strip().splitlines()
        # The launcher is the first to create a file (scenario.yaml), before any process starts.
        check(last == ["mrvs_run: error: cannot create " + os.path.join(out, "scenario.yaml") + ": Permission denied"],
              f"not one line that names the file and the cause: {last}")
        check(os.listdir(out) == [], f"files left in the unwritable folder: {os.listdir(out)}")
        # A camera server (user nobody) that cannot make a run's folder tells that run's controller at
        # once, and stays up for the next run.
        cam_out = os.path.join(top, "camera_out")
        os.makedirs(cam_out)
        server = subprocess.Popen(["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups",
                                   os.path.join(top, "bin", "mrvs_camera"), "serve", "--config", "default.yaml",
                                   "--out", cam_out, "--lcm-url", LCM_URL], stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True, cwd=top)
        try:
            ctl_out = ctx.out("unwritable_camera_run")
            t0 = time.monotonic()
            r, _ = ctx.run("config/default.yaml", ctl_out, sets=["duration_sec=1.0", "output.plots=false",
                                                                 "pipeline.peer_timeout_sec=20"],
                           extra=["--camera", "external", "--lcm-url", LCM_URL], expect_rc=1)
            took = time.monotonic() - t0
            # The camera tells its controller at once (ReportCameraFailure), so the run ends well before the
            # controller's own 20 s timeout: 15 s fails a controller that only timed out.
            last = r.stderr.strip().splitlines()[-1]
            check("the camera failed: cannot create the output folder " + cam_out + "/" in last and
                  "Permission denied" in last, f"the controller did not hear why: {last}")
            check(took < 15, f"the controller took {took:.1f} s to hear it (its timeout is 20 s)")
            check(server.poll() is None, "the camera server did not stay up")
        finally:
            server.send_signal(signal.SIGINT)
            out_s, err_s = server.communicate(timeout=30)
            print(out_s, err_s)
    finally:
        shutil.rmtree(top, ignore_errors=True)


@case
def frame_drops(ctx):
    out = ctx.out("frame_drops")
    ctx.run("config/default.yaml", out, sets=["faults.drop_every=5", "faults.drop_frames=[101, 102, 103]"])
    s = summary(out)
    # Frames 5, 10, ..., 245 (49) and 101-103 (3, none a multiple of 5): 52 of the 250 (duration_sec = 10 s
    # of config/default.yaml at Ty = 40 ms). Every other frame is valid: the target stays in view.
    expected = len({i for i in range(1, 250) if i % 5 == 0} | {101, 102, 103})
    check(s["complete"], "run incomplete")
    check(s["frames_dropped"] == expected, f"{s['frames_dropped']} frames dropped, expected {expected}")
    check(s["frames_valid"] == 250 - expected, f"{s['frames_valid']} valid")
    _, rows = read_csv(os.path.join(out, "frames.csv"))
    header = read_csv(os.path.join(out, "frames.csv"))[0]
    dropped = [int(float(r[0])) for r in rows if r[header.index("valid")] == "0"]
    check(sorted(dropped) == sorted({i for i in range(1, 250) if i % 5 == 0} | {101, 102, 103}), "wrong frames dropped")
    # Recovers: the steady state still rejects the motion. The bound is the Fig. 9 cases' 3x of the exact
    # linear model (FIG9_MULTIRATE_RATIO_MAX: what the loop adds) plus the image noise that the feedforward's
    # latched estimate keeps from fewer frames (noise_allowance, a lower bound of it), which at this camera's
    # f = 800 px (twice the Fig. 9 scenarios' metres per pixel) is the larger part. Measured: 0.041 mm
    # against a bound of 0.104 mm (linear 0.0102 mm, allowance 0.074 mm).
    rms, lin = s["errors"]["steady_rms_m"], s["linear"]["steady_rms_m"]
    noise = noise_allowance(s)
    print(f"with drops: steady RMS {rms * 1e3:.4f} mm, linear {lin * 1e3:.4f} mm, noise allowance {noise * 1e3:.4f} mm")
    check(rms <= FIG9_MULTIRATE_RATIO_MAX * lin + noise,
          f"steady RMS {rms} with drops > {FIG9_MULTIRATE_RATIO_MAX}x linear {lin} + noise allowance {noise}")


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
    # The pacing rule: arm step k starts no earlier than k h after the first one (an absolute deadline,
    # clock_nanosleep), and the loop's wall time holds them all, so it is at least the last step's deadline,
    # simulated_sec - h (1 us for the deadline's rounding to the clock's nanoseconds). A run that skipped the
    # pacing of its last frame would be a frame short.
    h = s["timing"]["arm_period_sec"]
    check(s["wall_sec"] >= s["simulated_sec"] - h - 1e-6,
          f"paced run took {s['wall_sec']} s for {s['simulated_sec']} s simulated")
    # Every arm step is paced and its lateness recorded (figures, not bounds: a shared machine decides them;
    # 0 is the first step's, the clock's origin, and no step starts before its deadline).
    late = s["realtime_lateness_us"]
    steps = round(s["simulated_sec"] / s["timing"]["arm_period_sec"])
    print(f"lateness of {late['steps']} arm steps: p50 {late['p50']:.0f} us, p99 {late['p99']:.0f} us, max {late['max']:.0f} us")
    check(late["steps"] == steps, f"{late['steps']} steps paced of {steps}")
    check(0 <= late["p50"] <= late["p99"] <= late["max"], f"percentiles out of order: {late}")
    # How the paced thread was scheduled: SCHED_FIFO at pipeline/scheduling.h's kRealtimePacingPriority (10)
    # where the process may (asked of a child here first), else the default and why.
    got = s.get("realtime_scheduling", "")
    fifo = fifo_allowed(10, reset_on_fork=False)
    check(got == "SCHED_FIFO priority 10" if fifo else got.startswith("SCHED_OTHER: SCHED_FIFO refused: "),
          f"realtime_scheduling: {got!r} (SCHED_FIFO priority 10 {'allowed' if fifo else 'refused'} here)")
    lockstep = ctx.out("realtime_lockstep")
    r, _ = ctx.run("config/default.yaml", lockstep, sets=["duration_sec=1.0", "output.plots=false"])
    check("realtime_lateness_us" not in summary(lockstep), "a lockstep run reports pacing")
    # The paced run simulates a frame ahead of the wall clock (the camera renders frame i + 1 while frame i
    # plays out): it computes exactly what the lockstep run computes, images and videos included.
    for f in ("errors.csv", "frames.csv", "camera.mp4", "world.mp4"):
        check(filecmp.cmp(os.path.join(out, f), os.path.join(lockstep, f), shallow=False),
              f"{f} of the paced run differs from the lockstep run's")


@case
def progress(ctx):
    # On a terminal, one line rewritten while the run goes (simulated time, frames, |e|, real-time factor),
    # erased before the summary; into a pipe or a file, nothing but the summary.
    out = ctx.out("progress")
    cmd = ctx.run_cmd("config/default.yaml", out, sets=["duration_sec=1.0", "output.plots=false", "output.video=false"],
                      extra=["--realtime"])
    rc, text = run_on_terminal(cmd, timeout=60)
    updates = text.count("\r  t = ")
    print(f"{updates} progress updates on the terminal; last: {text.split(chr(13))[-2] if updates else ''!r}")
    check(rc == 0, f"exit {rc}")
    # The node rewrites the line at the first frame's end 200 ms after the last time (controller_node.cc) and
    # at the last frame. Paced, the loop lasts at least 1 s, so 4 times (200 ms plus at most a 40 ms frame
    # apart) and the last: about 5. 3 leaves room below that, and still fails a line written once or twice.
    check(updates >= 3, f"{updates} progress updates in a 1 s paced run (expected about 5)")
    # 25 frames: duration_sec = 1.0 at Ty = 40 ms.
    check("frame 25 of 25" in text and "x real time" in text, "the last update does not show the whole run")
    check("\r\033[Kmrvs_run: default" in text, "the progress line is not erased before the summary")
    r, _ = ctx.run("config/default.yaml", ctx.out("progress_pipe"),
                   sets=["duration_sec=1.0", "output.plots=false", "output.video=false"])
    check("\r" not in r.stdout and "\033" not in r.stdout and r.stdout.startswith("mrvs_run: default"),
          f"output into a pipe is not only the summary: {r.stdout[:200]!r}")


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
        pos += 28  # the event header above: 4 + 8 + 8 + 4 + 4 bytes
        ch = data[pos:pos + clen].decode()
        pos += clen + dlen
        counts[ch] = counts.get(ch, 0) + 1
    print("events per channel:", counts)
    s = summary(out)
    frames, run = s["frames_total"], f"MRVS_{s['run_id']}_"
    check(set(counts) == {run + c for c in ("CAPTURE", "FEATURE", "ARM_STATE", "INPUT", "CONTROL")},
          f"channels are not the run's own ({run}...): {sorted(counts)}")
    # A request and an answer per frame, more for a frame asked again (retry_interval_sec).
    check(counts[run + "CAPTURE"] >= frames and counts[run + "FEATURE"] >= frames, f"log misses frames: {counts}")
    # The intersample signals: N = Ty / Tu inputs per frame, and the arm every Tu (the default period).
    n_inputs = round(s["timing"]["output_period_sec"] / s["timing"]["input_period_sec"])
    check(counts[run + "INPUT"] == frames * n_inputs, f"{counts[run + 'INPUT']} input messages for {frames} frames x N = {n_inputs}")
    check(counts[run + "ARM_STATE"] == frames * n_inputs, f"{counts[run + 'ARM_STATE']} arm states, one per Tu expected")
    # At least the camera's READY and the end (STOP, DONE); READY repeats every kReadyIntervalSec, STOP until DONE.
    check(counts[run + "CONTROL"] >= 2, "no READY/STOP/DONE in the log")
    # The summary's account of the log is the log's: every event counted, none lost.
    got = s.get("lcm_log", {})
    check(got.get("complete") is True and got.get("missing") == 0 and got.get("kernel_drops") == 0,
          f"the summary says the log is not whole: {got}")
    check(got.get("messages") == sum(counts.values()) and got.get("messages_by_channel") == counts,
          f"the summary counts {got.get('messages_by_channel')}, the log holds {counts}")

    # A log that lost messages says so and exits 1, and the run's own results stay whole. A sender on the
    # run's channels whose numbering jumps (LCM numbers each sender's messages: 0, then 3) has lost two
    # messages on the way, as a starved receiver would have.
    import socket
    lossy = ctx.out("lcm_log_lossy")
    os.makedirs(lossy, exist_ok=True)
    lossy_log = os.path.join(lossy, "run.lcmlog")
    p = subprocess.Popen(ctx.run_cmd("config/default.yaml", lossy, sets=["duration_sec=2.0", "output.plots=false"],
                                     extra=["--lcm-url", LCM_URL, "--realtime", "--lcm-log", lossy_log]),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    note = f"MRVS_{run_id_of(lossy)}_NOTE".encode()  # a channel of the run's that no process subscribes
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sender.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    for seqno in (0, 3):
        sender.sendto(struct.pack(">II", 0x4C433032, seqno) + note + b"\0" + b"note", ("239.255.76.67", 7667))
    sender.close()
    stdout, stderr = p.communicate(timeout=120)
    print(stdout, stderr)
    check(p.returncode == 1, f"a log that lost messages: exit {p.returncode}, expected 1")
    check("the LCM log is incomplete" in stderr and "2 messages never reached it" in stderr,
          f"the error does not say what the log lost: {stderr.strip()}")
    check("INCOMPLETE: 2 messages never reached it" in stdout, "the console's LCM log line does not say it")
    s = summary(lossy)
    got = s.get("lcm_log", {})
    check(s["complete"] and s["frames_done"] == s["frames_total"], "the run's own results were not kept")
    # seqnos 0 and 3 of one sender: 1 and 2 never came; the two notes themselves are in the log.
    check(got.get("complete") is False and got.get("missing") == 2, f"the summary's account of the log: {got}")
    check(got["messages_by_channel"].get(note.decode()) == 2, f"the two notes are not in the log: {got}")


class Xvfb:
    """A virtual X display on the first free display number (Xvfb -displayfd picks it), for the GUI tools;
    windows open at (0, 0) without decorations, as there is no window manager."""
    def __init__(self, log, size="2100x1200"):
        import select
        for tool, package in (("Xvfb", "xvfb"), ("xdotool", "xdotool"), ("import", "imagemagick")):
            check(shutil.which(tool), f"no {tool}: install {package} (scripts/setup.sh)")
        r, w = os.pipe()
        with open(log, "w") as f:
            self.proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", size + "x24", "-nolisten", "tcp"],
                                         pass_fds=(w,), stdout=f, stderr=subprocess.STDOUT)
        os.close(w)
        # Xvfb writes the number, then a newline, and gives up if the pipe is closed in between.
        number, deadline = b"", time.monotonic() + 15
        try:
            while not number.endswith(b"\n") and time.monotonic() < deadline:
                ready, _, _ = select.select([r], [], [], max(0.0, deadline - time.monotonic()))
                chunk = os.read(r, 16) if ready else b""
                if not chunk:
                    break
                number += chunk
        finally:
            os.close(r)
        if not number.endswith(b"\n") or self.proc.poll() is not None:
            self.close()
            raise Failure(f"Xvfb did not start (is the xvfb package installed?): {open(log).read().strip()}")
        number = number.decode().strip()
        self.env = dict(os.environ, DISPLAY=":" + number)

    def xdotool(self, *args):
        return subprocess.run(["xdotool"] + [str(a) for a in args], env=self.env, capture_output=True, text=True,
                              timeout=10)

    def windows(self, name_regex):
        """Visible windows whose name matches: {id: name}."""
        found = {}
        for wid in self.xdotool("search", "--onlyvisible", "--name", name_regex).stdout.split():
            name = self.xdotool("getwindowname", wid).stdout.strip()
            if name:
                found[wid] = name
        return found

    def screenshot(self, path):
        r = subprocess.run(["import", "-window", "root", path], env=self.env, capture_output=True, text=True,
                           timeout=30)
        check(r.returncode == 0 and os.path.getsize(path) > 0, f"no screenshot {path}: {r.stderr.strip()}")

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()


def stop(p, timeout=10):
    """Ends a process the test started: SIGTERM, then SIGKILL if it is still there after `timeout`."""
    if p is None or p.poll() is not None:
        return
    p.terminate()
    try:
        p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()


@case
def lcm_spy(ctx):
    # scripts/lcm-spy.sh --join PID, the documented way to watch a run, against a --realtime run on a
    # virtual display: the spy's window appears, its channel table lists the run's own channels, and a
    # double-click on each row opens that channel's field view (lcm-spy's ObjectPanel, which needs
    # jchart2d), a window named after the channel. Nothing the spy prints names an exception or error.
    # The screenshot (lcm_spy.png in the case's folder) shows the table and the field views.
    out = ctx.out("lcm_spy")
    os.makedirs(out)
    run_out = os.path.join(out, "run")
    spy_log = os.path.join(out, "spy.log")
    shot = os.path.join(out, "lcm_spy.png")
    x = run = spy = None

    def spy_said():
        """What the spy printed that names an exception or error (else its last lines), for a message."""
        lines = open(spy_log).read().splitlines()
        bad = [l.strip() for l in lines if "Exception" in l or "Error" in l]
        return " | ".join(bad[:3] if bad else lines[-5:]) + f" (all of it: {spy_log})"

    try:
        x = Xvfb(os.path.join(out, "xvfb.log"))
        run = subprocess.Popen(ctx.run_cmd("config/default.yaml", run_out,
                                           sets=["duration_sec=8", "output.plots=false", "output.video=false"],
                                           extra=["--lcm-url", LCM_URL, "--realtime"]),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        run_id = run_id_of(run_out)
        prefix = f"MRVS_{run_id}_"
        with open(spy_log, "w") as log:
            spy = subprocess.Popen(["scripts/lcm-spy.sh", "--join", str(run.pid), "--lcm-url", LCM_URL],
                                   stdout=log, stderr=subprocess.STDOUT, env=x.env)
        deadline = time.monotonic() + 20
        while not x.windows("^LCM Spy$"):
            check(spy.poll() is None, f"lcm-spy.sh exited {spy.returncode}: {spy_said()}")
            check(time.monotonic() < deadline, f"no 'LCM Spy' window after 20 s: {spy_said()}")
            time.sleep(0.2)
        main_window = next(iter(x.windows("^LCM Spy$")))

        views = {}  # window id -> name of every field view opened so far
        tiles = [(805, 0), (1450, 0), (0, 605), (645, 605), (1290, 605)]  # 640 x 590 views around the table

        def open_field_views(required, timeout):
            # Double-click every row of the channel table (rows of 16 px under a header of about 20 px; the
            # 800 x 600 window is at (0, 0), as there is no window manager), raising the table above the
            # views first, until the views of the required channels are open and a pass opens no other;
            # the new views are then tiled beside and under the table.
            deadline = time.monotonic() + timeout
            while True:
                for row in range(len(views) + 2):
                    x.xdotool("windowraise", main_window)
                    x.xdotool("mousemove", "--sync", 100, 28 + 16 * row, "click", "--repeat", 2, "--delay", 80, 1)
                    time.sleep(0.15)
                time.sleep(0.5)
                new = {w: n for w, n in x.windows("^MRVS_").items() if w not in views}
                for w, n in new.items():
                    k = len(views)
                    left, top = tiles[k] if k < len(tiles) else (1290 + 30 * (k - 4), 605 + 30 * (k - 4))
                    x.xdotool("windowsize", w, 640, 590)
                    x.xdotool("windowmove", w, left, top)
                    views[w] = n
                check(spy.poll() is None, f"lcm-spy exited {spy.returncode}: {spy_said()}")
                names = set(views.values())
                if required <= names and not new:
                    break
                check(time.monotonic() < deadline,
                      f"field views open: {sorted(names)}, expected at least {sorted(required)}; "
                      f"spy output: {spy_said()}")
            check(all(n.startswith(prefix) for n in names), f"channels of another run: {sorted(names)}")
            return names

        # While the run is on: the streaming channels (CONTROL carried READY before the spy started).
        # (30 s: a pass over the rows costs about 0.3 s a row with xdotool on a busy 2-core machine)
        names = open_field_views({prefix + c for c in ("ARM_STATE", "CAPTURE", "FEATURE")}, 30)
        print(f"field views during the run: {sorted(names)}")
        x.screenshot(os.path.join(out, "lcm_spy_live.png"))
        stdout, stderr = run.communicate(timeout=60)
        print(stdout)
        check(run.returncode == 0, f"the watched run failed: exit {run.returncode}: {stderr}")
        # The run's end (STOP, DONE) on CONTROL adds its row.
        names = open_field_views(names | {prefix + "CONTROL"}, 30)
        time.sleep(0.3)
        x.screenshot(shot)
        print(f"field views after the run: {sorted(names)}; screenshot {shot}")
        text = open(spy_log).read()
        check("Exception" not in text and "Error" not in text, f"lcm-spy printed errors: {spy_said()}")
        import re
        types = re.search(r"Found (\d+) LCM types", text)
        check(types and int(types.group(1)) > 0, f"lcm-spy found none of the project's LCM types: {text}")
    finally:
        if x is not None and not os.path.exists(shot):
            try:
                x.screenshot(shot)  # what the display showed when the case failed
            except (Failure, OSError, subprocess.SubprocessError):
                pass
        stop(spy)
        stop(run)
        if x is not None:
            x.close()


@case
def compare(ctx):
    """mrvs_compare on two short Fig. 9 runs (multirate feedback, single rate): compare.csv and compare.json
    hold each run's summary.json values, the plots are PNGs of a natural size, the printed table names the
    runs; runs of another Ty, folders that are not runs and wrong --labels are refused (exit 2, one line)."""
    tool = os.path.join(ctx.bin, "mrvs_compare")
    short = ["duration_sec=2", "output.video=false"]
    fb, sr = ctx.out("compare_feedback"), ctx.out("compare_single_rate")
    ctx.run("config/paper_fig9_feedback.yaml", fb, sets=short)
    ctx.run("config/paper_fig9_single_rate.yaml", sr, sets=short)

    def compare_cmd(dirs, out, extra=()):
        t0 = time.monotonic()
        r = subprocess.run([tool, *dirs, "--out", out, *extra], capture_output=True, text=True, timeout=300)
        return r, time.monotonic() - t0

    def refused(dirs, extra, wanted, out=None):
        out = out or ctx.out("compare_refused")
        r, _ = compare_cmd(dirs, out, extra)
        lines = r.stderr.splitlines()
        check(r.returncode == 2, f"mrvs_compare {dirs} {extra}: exit {r.returncode}, expected 2: {r.stderr}")
        check(len(lines) == 1 and lines[0].startswith("mrvs_compare: error: ") and wanted in lines[0],
              f"mrvs_compare {dirs} {extra}: expected one line with '{wanted}', got {lines}")
        check(not os.path.exists(os.path.join(out, "compare.csv")), f"a refused comparison wrote {out}/compare.csv")
        print(f"refused: {lines[0]}")

    def svg_parts(path):
        """A figure's lines (their points) and circles, from the well-formed SVG document."""
        import xml.etree.ElementTree as ET
        check(os.path.isfile(path), f"{path} missing")
        root = ET.parse(path).getroot()
        ns = "{http://www.w3.org/2000/svg}"
        check(root.tag == ns + "svg", f"{path} is not an SVG document")
        lines = [[tuple(map(float, p.split(","))) for p in e.get("points").split()] for e in root.iter(ns + "polyline")]
        return lines, list(root.iter(ns + "circle"))

    def at(s, path):
        for k in path.split("."):
            if not isinstance(s, dict) or k not in s:
                return None
            s = s[k]
        return s

    out = ctx.out("compare_out")
    r, wall = compare_cmd([fb, sr], out)
    sys.stdout.write(r.stdout)
    sys.stderr.write(r.stderr)
    check(r.returncode == 0, f"mrvs_compare: exit {r.returncode}: {r.stderr}")
    print(f"mrvs_compare on two runs: {wall:.2f} s")
    labels = ["paper_fig9_feedback", "paper_fig9_single_rate"]
    sums = [summary(fb), summary(sr)]
    # compare.csv: one column per run, each value the summary's (read here independently).
    header, rows = read_csv(os.path.join(out, "compare.csv"))
    check(header == ["metric"] + labels, f"compare.csv header {header}")
    where = {m: "errors." + m for m in ("steady_rms_m", "steady_rms_x_m", "steady_rms_y_m", "steady_max_m",
                                        "initial_error_m", "peak_error_m", "settle_time_sec")}
    where.update({m: m for m in ("frames_valid", "frames_dropped", "frames_invalid", "feature_error_rms_px",
                                 "steady_rms_vs_linear", "realtime_factor")})
    where["linear_steady_rms_m"] = "linear.steady_rms_m"
    table = {row[0]: row[1:] for row in rows}
    check(set(where) <= set(table), f"compare.csv lacks {sorted(set(where) - set(table))}")
    check("switch_instant_sec" not in table, "switch figures for runs without a switch")
    for metric, path in where.items():
        for label, s, cell in zip(labels, sums, table[metric]):
            want = at(s, path)
            if want is None:
                check(cell == "", f"compare.csv {metric} ({label}) = '{cell}', summary.json has none")
            else:
                check(cell != "" and float(cell) == float(want),
                      f"compare.csv {metric} ({label}) = '{cell}', summary.json {path} = {want}")
    # compare.json: the runs and the same metrics.
    with open(os.path.join(out, "compare.json")) as f:
        cj = json.load(f)
    check([r_["label"] for r_ in cj["runs"]] == labels, f"compare.json labels {[r_['label'] for r_ in cj['runs']]}")
    for run, d, s in zip(cj["runs"], (fb, sr), sums):
        check(run["dir"] == os.path.abspath(d), f"compare.json dir {run['dir']}, expected {os.path.abspath(d)}")
        for k in ("scenario", "controller", "scenario_hash"):
            check(run[k] == s[k], f"compare.json {run['label']} {k} = {run[k]}, summary.json {s[k]}")
    for metric, path in where.items():
        for label, s in zip(labels, sums):
            check(cj["metrics"][metric][label] == at(s, path), f"compare.json {metric} ({label})")
    # The plots and the page.
    # The overlays: each run's line on both axes (2 runs x 2 axes = 4 lines, each of more than 100 points:
    # a 2 s run's 2001 samples, reduced per pixel column, not a stub); over the steady window, each run's
    # rejection points t = i Ty + nu_k Ty marked on both axes (counted here from summary.json's timing), and
    # two legend marks.
    lines, _ = svg_parts(os.path.join(out, "compare_errors.svg"))
    check(len(lines) == 4 and all(len(l_) > 100 for l_ in lines), f"compare_errors.svg: {[len(l_) for l_ in lines]} points")
    lines, circles = svg_parts(os.path.join(out, "compare_steady.svg"))
    check(len(lines) == 4 and all(len(l_) > 100 for l_ in lines), f"compare_steady.svg: {[len(l_) for l_ in lines]} points")
    t_end = min(float(read_csv(os.path.join(d, "errors.csv"))[1][-1][0]) for d in (fb, sr))
    t0 = max(s["timing"]["base_period_sec"] for s in sums)
    marks = 0
    for s in sums:
        ty, nu = s["timing"]["output_period_sec"], s["timing"]["nu"] or [1.0]
        marks += len({round((i + v) * ty, 9) for i in range(int((t_end - t0) / ty) - 2, int(t_end / ty) + 2) for v in nu
                      if t_end - t0 - 1e-9 <= (i + v) * ty <= t_end + 1e-9})
    check(len(circles) == 2 * marks + 2, f"compare_steady.svg: {len(circles)} marks, expected 2 x {marks} + 2")
    page = open(os.path.join(out, "compare.html")).read()
    for d in (fb, sr):
        check(os.path.relpath(os.path.join(d, "report.html"), out) in page, f"compare.html does not link {d}'s report")
    check_page(os.path.join(out, "compare.html"))
    # The printed table: both labels on its header line, lengths in mm.
    lines = r.stdout.splitlines()
    check(any(all(l_ in line for l_ in labels) and line.split()[0] == "metric" for line in lines),
          f"no table header naming {labels}: {r.stdout}")
    rms_line = [line.split() for line in lines if line.split()[:2] == ["steady_rms", "[mm]"]]
    check(len(rms_line) == 1 and len(rms_line[0]) == 4, f"no steady_rms [mm] row: {r.stdout}")
    for shown, s in zip(rms_line[0][2:], sums):
        # Printed with 4 significant digits (mrvs_compare's {:.4g}): within half a unit of the 4th, at most
        # 5e-4 relative; 1e-3 allows that with room.
        mm = 1e3 * s["errors"]["steady_rms_m"]
        check(abs(float(shown) - mm) <= 1e-3 * mm, f"steady RMS printed {shown} mm, summary.json {mm} mm")

    # --labels, and labels made unique for two runs of one scenario (a copy of a run folder).
    out2 = ctx.out("compare_labels")
    r, _ = compare_cmd([fb, sr], out2, ["--labels", "multirate,single_rate", "--no-plots"])
    check(r.returncode == 0, f"--labels: exit {r.returncode}: {r.stderr}")
    check(read_csv(os.path.join(out2, "compare.csv"))[0] == ["metric", "multirate", "single_rate"], "--labels ignored")
    check(not os.path.exists(os.path.join(out2, "compare_errors.svg")), "--no-plots drew plots")
    copy = ctx.out("compare_feedback_copy")
    shutil.copytree(fb, copy)
    r, _ = compare_cmd([fb, copy], out2, ["--no-plots"])
    check(r.returncode == 0, f"two runs of one scenario: exit {r.returncode}: {r.stderr}")
    h2 = read_csv(os.path.join(out2, "compare.csv"))[0]
    check(len(set(h2[1:])) == 2 and all(h.startswith("paper_fig9_feedback") for h in h2[1:]),
          f"labels of two runs of one scenario: {h2}")

    # Refusals.
    for bad in ("a", "a,b,c", "a,a", "a,", ""):
        refused([fb, sr], ["--labels", bad], "labels" if bad else "needs a non-empty value")
    refused([fb], [], "at least two run folders")
    refused([fb, sr], ["--bogus"], "unknown option")
    empty = ctx.out("compare_not_a_run")
    os.makedirs(empty)
    refused([fb, empty], [], f"{empty} is not a run folder (no summary.json)")
    shutil.copy(os.path.join(fb, "summary.json"), empty)
    refused([fb, empty], [], f"{empty} is not a run folder (no errors.csv)")
    refused([fb, os.path.join(empty, "nothing")], [], "is not a run folder")
    ty = ctx.out("compare_ty")
    ctx.run("config/paper_fig9_feedback.yaml", ty,
            sets=short + ["output.plots=false", "timing.output_period_sec=0.02", "timing.input_period_sec=0.01"])
    refused([fb, ty], [], "runs differ in timing: timing.output_period_sec = 0.04 (paper_fig9_feedback@compare_feedback)"
                          " vs 0.02 (paper_fig9_feedback@compare_ty)")
    # A run that stopped early (its errors.csv cut to its first second): another time axis.
    cut = ctx.out("compare_cut")
    shutil.copytree(fb, cut)
    with open(os.path.join(cut, "errors.csv")) as f:
        text = f.read().splitlines(keepends=True)
    with open(os.path.join(cut, "errors.csv"), "w") as f:
        f.writelines(text[:1002])  # the header and the 1001 samples of t = 0 to 1 s at h = 1 ms
    refused([fb, cut], ["--labels", "a,b"], "runs differ in timing: errors.csv t_sec = 0 to 2 s (a) vs 0 to 1 s (b)")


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
