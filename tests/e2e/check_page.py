"""Opens an HTML page in headless Chromium and checks that everything on it works.

usage: /usr/bin/python3 tests/e2e/check_page.py PAGE.html [--screenshot OUT.png] [--width 1200] [--timeout 30]

Starts /usr/bin/chromium headless with a temporary profile, drives it over the DevTools protocol
(python3-websocket, 127.0.0.1 only), opens file:///abs/PAGE.html, waits for the load event, then checks:
  console   no console.error, no uncaught exception, no error in the browser log (a file the page
            references that is missing is one)
  images    every <img> has loaded (complete, naturalWidth > 0)
  videos    every <video> reaches readyState 4 (HAVE_ENOUGH_DATA), has a picture (videoWidth > 0) and,
            after play(), its currentTime advances and new frames are decoded (webkitDecodedFrameCount)
  links     every <a href> to a file:// URL names a file that exists
One line per check, then `check_page: ok` (exit 0) or `check_page: FAILED: <reason>` (exit 1); exit 2 for
bad usage (no such page). --screenshot writes a full-page PNG, --width CSS pixels wide (scale 1).
Chromium is always stopped and its profile removed; the script gives up after --timeout seconds.
"""
import argparse
import base64
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request

try:
    import websocket
except ImportError:
    print("check_page: no websocket module: needs python3-websocket, run with /usr/bin/python3", file=sys.stderr)
    sys.exit(2)

CHROMIUM = "/usr/bin/chromium"
PLAY_WAIT_SEC = 1.0      # how long a video plays before its currentTime must have moved
MEDIA_ERRORS = {1: "MEDIA_ERR_ABORTED", 2: "MEDIA_ERR_NETWORK", 3: "MEDIA_ERR_DECODE",
                4: "MEDIA_ERR_SRC_NOT_SUPPORTED"}


class Failure(Exception):
    """A check failed, or the browser could not be driven: the message is the one-line reason."""


class Deadline(Exception):
    pass


class Browser:
    def __init__(self, width, deadline):
        self.deadline = deadline
        self.width = width
        self.tmp = tempfile.mkdtemp(prefix="check_page-")
        self.profile = os.path.join(self.tmp, "profile")
        os.mkdir(self.profile)
        self.log_path = os.path.join(self.tmp, "chromium.log")
        self.proc = None
        self.ws = None
        self.next_id = 0
        self.events = []

    def left(self):
        return self.deadline - time.monotonic()

    def start(self):
        with open(self.log_path, "wb") as log:
            self.proc = subprocess.Popen(
                [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--remote-debugging-port=0",
                 "--user-data-dir=" + self.profile, "--autoplay-policy=no-user-gesture-required",
                 "--no-first-run", "--no-default-browser-check", "--disable-background-networking",
                 "--disable-extensions", "--mute-audio", "--hide-scrollbars",
                 f"--window-size={self.width},900", "about:blank"],
                stdin=subprocess.DEVNULL, stdout=log, stderr=log, start_new_session=True)
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        ws_url = None
        while ws_url is None:
            if self.proc.poll() is not None:
                raise Failure(f"chromium exited with status {self.proc.returncode} before DevTools was up: "
                              + self.log_tail())
            if self.left() <= 0:
                raise Deadline()
            ws_url = self.devtools_url(port_file)
            if ws_url is None:
                time.sleep(0.05)
        port = urllib.parse.urlsplit(ws_url).port
        page_ws = self.page_target(port)
        self.ws = websocket.create_connection(page_ws, timeout=max(1.0, self.left()), suppress_origin=True,
                                              http_no_proxy=["127.0.0.1", "localhost"])

    def devtools_url(self, port_file):
        """ws://127.0.0.1:PORT/devtools/browser/ID from DevToolsActivePort, else from chromium's stderr."""
        try:
            with open(port_file) as f:
                lines = f.read().split("\n")
            if len(lines) >= 2 and lines[0].strip().isdigit() and lines[1].strip():
                return f"ws://127.0.0.1:{lines[0].strip()}{lines[1].strip()}"
        except OSError:
            pass
        try:
            with open(self.log_path, errors="replace") as f:
                for line in f:
                    if line.startswith("DevTools listening on ws://"):
                        return line.split(" on ", 1)[1].strip()
        except OSError:
            pass
        return None

    def page_target(self, port):
        opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))
        while True:
            try:
                with opener.open(f"http://127.0.0.1:{port}/json/list", timeout=max(0.5, self.left())) as r:
                    targets = json.load(r)
                for t in targets:
                    if t.get("type") == "page" and t.get("webSocketDebuggerUrl"):
                        return t["webSocketDebuggerUrl"]
            except OSError:
                pass
            if self.left() <= 0:
                raise Deadline()
            time.sleep(0.05)

    def log_tail(self):
        try:
            with open(self.log_path, errors="replace") as f:
                lines = [line.strip() for line in f if line.strip()]
            return lines[-1] if lines else "(no output)"
        except OSError:
            return "(no output)"

    # --- DevTools protocol -------------------------------------------------------------------------
    def recv(self, until):
        """Reads one message, waiting at most until the monotonic time `until`; None on timeout."""
        wait = min(until, self.deadline) - time.monotonic()
        if wait <= 0:
            if time.monotonic() >= self.deadline:
                raise Deadline()
            return None
        self.ws.settimeout(wait)
        try:
            msg = json.loads(self.ws.recv())
        except websocket.WebSocketTimeoutException:
            if time.monotonic() >= self.deadline:
                raise Deadline()
            return None
        except (websocket.WebSocketException, OSError) as e:
            raise Failure(f"lost the DevTools connection: {e}")
        if "id" not in msg:
            self.events.append(msg)
        return msg

    def call(self, method, **params):
        self.next_id += 1
        call_id = self.next_id
        self.ws.send(json.dumps({"id": call_id, "method": method, "params": params}))
        while True:
            msg = self.recv(self.deadline)
            if msg is not None and msg.get("id") == call_id:
                if "error" in msg:
                    raise Failure(f"{method}: {msg['error'].get('message', msg['error'])}")
                return msg.get("result", {})

    def pump(self, seconds):
        """Collects events for `seconds`."""
        until = time.monotonic() + seconds
        while time.monotonic() < until:
            self.recv(until)

    def wait_event(self, method, seconds):
        until = time.monotonic() + seconds
        seen = len(self.events)
        while True:
            for e in self.events[seen:]:
                if e.get("method") == method:
                    return e
            seen = len(self.events)
            if self.recv(until) is None and time.monotonic() >= until:
                return None

    def evaluate(self, expression, await_promise=False):
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=await_promise)
        if "exceptionDetails" in r:
            raise Failure(f"evaluating a check failed: {describe_exception(r['exceptionDetails'])}")
        return r["result"].get("value")

    def close(self):
        if self.ws is not None:
            try:
                self.ws.close()
            except Exception:
                pass
        if self.proc is not None and self.proc.poll() is None:
            for sig, wait in ((signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
                try:
                    os.killpg(self.proc.pid, sig)   # the group of the chromium we started, and its children
                except ProcessLookupError:
                    break
                try:
                    self.proc.wait(timeout=wait)
                    break
                except subprocess.TimeoutExpired:
                    continue
        if self.proc is not None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)   # helpers left behind by the browser process
            except (ProcessLookupError, PermissionError):
                pass
        for _ in range(20):
            shutil.rmtree(self.tmp, ignore_errors=True)
            if not os.path.exists(self.tmp):
                break
            time.sleep(0.1)


def describe_exception(d):
    exc = d.get("exception") or {}
    text = exc.get("description") or d.get("text") or "exception"
    text = text.split("\n")[0]
    where = d.get("url", "")
    if where:
        where = f" ({os.path.basename(urllib.parse.urlsplit(where).path)}:{d.get('lineNumber', 0) + 1})"
    return text + where


def page_errors(events):
    """Console errors, uncaught exceptions and error log entries among the collected events."""
    errors = []
    for e in events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            args = [a.get("value", a.get("description", "")) for a in p.get("args", [])]
            errors.append("console." + p["type"] + ": " + " ".join(str(a) for a in args))
        elif m == "Runtime.exceptionThrown":
            errors.append("uncaught exception: " + describe_exception(p.get("exceptionDetails", {})))
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            entry = p["entry"]
            url = entry.get("url", "")
            errors.append(f"log ({entry.get('source', '')}): {entry.get('text', '')}" + (f" {url}" if url else ""))
    return errors


def file_path(url):
    """The local path of a file:// URL, else None."""
    parts = urllib.parse.urlsplit(url)
    if parts.scheme != "file":
        return None
    return urllib.parse.unquote(parts.path)


IMAGES_JS = """Array.from(document.images).map(i => ({src: i.getAttribute('src') || '', url: i.currentSrc || i.src,
  complete: i.complete, w: i.naturalWidth, h: i.naturalHeight}))"""
VIDEOS_JS = """Array.from(document.querySelectorAll('video')).map(v => ({
  src: v.currentSrc || v.src || (v.querySelector('source') || {}).src || '',
  readyState: v.readyState, networkState: v.networkState, t: v.currentTime, duration: v.duration,
  w: v.videoWidth, h: v.videoHeight, decoded: v.webkitDecodedFrameCount === undefined ? -1 : v.webkitDecodedFrameCount,
  paused: v.paused, error: v.error ? {code: v.error.code, message: v.error.message} : null}))"""
PLAY_JS = """Promise.all(Array.from(document.querySelectorAll('video')).map(v => { v.muted = true;
  return v.play().then(() => '', e => String(e)); }))"""
LINKS_JS = "Array.from(document.querySelectorAll('a[href]')).map(a => a.href)"


def short(url):
    if url.startswith("data:"):
        return url[:30] + "..."
    return os.path.basename(file_path(url) or url) or url


def run_checks(b, page, width, screenshot):
    """Returns the list of (ok, line) and the first failure reason (None when all pass)."""
    results = []

    def report(ok, line):
        results.append((ok, line))
        print(("ok    " if ok else "FAIL  ") + line, flush=True)
        return ok

    for domain in ("Runtime", "Log", "Page"):
        b.call(domain + ".enable")
    b.call("Emulation.setDeviceMetricsOverride", width=width, height=900, deviceScaleFactor=1, mobile=False)
    url = "file://" + urllib.parse.quote(os.path.abspath(page))
    nav = b.call("Page.navigate", url=url)
    if nav.get("errorText"):
        raise Failure(f"could not open {url}: {nav['errorText']}")
    if b.wait_event("Page.loadEventFired", b.left()) is None:
        raise Deadline()
    report(True, f"load: {url}")

    # images: wait (within the deadline) until every one has finished, loaded or not; the last second of
    # the deadline is left to the checks after this one (a page's images, inline, take milliseconds)
    while True:
        images = b.evaluate(IMAGES_JS)
        if all(i["complete"] for i in images) or b.left() < 1:
            break
        b.pump(0.1)
    bad = [i for i in images if not (i["complete"] and i["w"] > 0)]
    if bad:
        report(False, "images: " + ", ".join(f"{short(i['url'])} did not load" for i in bad))
    else:
        report(True, f"images: {len(images)} loaded" +
               (" (" + ", ".join(f"{i['w']}x{i['h']}" for i in images) + ")" if images else ""))

    # videos: readyState 4, then play() and currentTime moves. The wait for readyState stops 2 s before the
    # deadline: the play test after it needs PLAY_WAIT_SEC and its evaluations.
    videos = b.evaluate(VIDEOS_JS)
    while videos and not all(v["readyState"] >= 4 or v["error"] for v in videos) and b.left() > 2:
        b.pump(0.1)
        videos = b.evaluate(VIDEOS_JS)
    ready = []
    for n, v in enumerate(videos):
        name = short(v["src"]) if v["src"] else f"video {n + 1} (no src)"
        path = file_path(v["src"])
        if v["readyState"] >= 4:
            ready.append(n)
            continue
        if path is not None and not os.path.exists(path):
            report(False, f"video {name}: no such file {path}")
        elif v["error"]:
            code = v["error"]["code"]
            report(False, f"video {name}: error {MEDIA_ERRORS.get(code, code)} (code {code}): "
                          f"{v['error']['message'] or 'no message'}; readyState {v['readyState']}")
        else:
            report(False, f"video {name}: readyState {v['readyState']} (not 4, HAVE_ENOUGH_DATA) "
                          f"after waiting, networkState {v['networkState']}")
    if ready:
        before = b.evaluate(VIDEOS_JS)
        played = b.evaluate(PLAY_JS, await_promise=True)
        b.pump(PLAY_WAIT_SEC)
        after = b.evaluate(VIDEOS_JS)
        for n in ready:
            v0, v1 = before[n], after[n]
            name = short(v1["src"])
            if played[n]:
                report(False, f"video {name}: play() failed: {played[n]}")
            elif v1["w"] <= 0 or v1["h"] <= 0:
                report(False, f"video {name}: readyState 4 but no picture (videoWidth x videoHeight "
                              f"{v1['w']} x {v1['h']})")
            elif v1["decoded"] >= 0 and v1["decoded"] <= v0["decoded"]:  # -1: the browser does not count them
                report(False, f"video {name}: currentTime {v0['t']:.2f} s -> {v1['t']:.2f} s but no frame "
                              f"decoded after play() ({v1['decoded']} frames in all)")
            elif v1["t"] > v0["t"]:
                report(True, f"video {name}: readyState 4, {v1['w']}x{v1['h']}, {v1['duration']:.2f} s, plays "
                             f"({v0['t']:.2f} s -> {v1['t']:.2f} s in {PLAY_WAIT_SEC:g} s, "
                             f"{v1['decoded'] - v0['decoded']} frames decoded)")
            else:
                report(False, f"video {name}: readyState 4 but currentTime stays at {v1['t']:.2f} s after play()"
                              + (f", error {v1['error']}" if v1["error"] else ""))
        b.evaluate("document.querySelectorAll('video').forEach(v => v.pause())")
    if not videos:
        report(True, "videos: none on the page")

    # links to local files
    links = b.evaluate(LINKS_JS)
    missing = []
    local = 0
    for href in links:
        path = file_path(urllib.parse.urldefrag(href)[0])
        if path is None:
            continue
        local += 1
        if not os.path.exists(path):
            missing.append(path)
    if missing:
        report(False, f"links: {len(missing)} of {local} local links point nowhere: " + ", ".join(missing))
    else:
        report(True, f"links: {local} local links, all present" + (f" ({len(links) - local} others)"
                                                                   if len(links) > local else ""))

    # console and log, last: the loads and plays above may have added errors
    b.pump(0.2)
    errors = page_errors(b.events)
    if errors:
        report(False, f"console: {len(errors)} error(s): " + " | ".join(errors))
    else:
        report(True, "console: no errors, no exceptions")

    if screenshot:
        metrics = b.call("Page.getLayoutMetrics")
        size = metrics.get("cssContentSize") or metrics["contentSize"]
        height = max(1, int(round(size["height"])))
        shot = b.call("Page.captureScreenshot", format="png", captureBeyondViewport=True, fromSurface=True,
                      clip={"x": 0, "y": 0, "width": width, "height": height, "scale": 1})
        data = base64.b64decode(shot["data"])
        tmp = screenshot + ".tmp"
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, screenshot)
        report(True, f"screenshot: {screenshot} ({width} x {height} px, {len(data) // 1024} KiB)")

    failed = [line for ok, line in results if not ok]
    return failed[0] if failed else None, len(failed)


def main():
    ap = argparse.ArgumentParser(prog="check_page.py", description=__doc__.split("\n")[0])
    ap.add_argument("page")
    ap.add_argument("--screenshot", metavar="OUT.png")
    ap.add_argument("--width", type=int, default=1200)
    ap.add_argument("--timeout", type=float, default=30.0)
    args = ap.parse_args()
    if not os.path.isfile(args.page):
        print(f"check_page: no such page: {args.page}", file=sys.stderr)
        return 2
    if args.width < 100 or args.width > 10000 or args.timeout <= 0:
        print("check_page: --width must be in [100, 10000] and --timeout > 0", file=sys.stderr)
        return 2

    start = time.monotonic()
    # A hard stop a little after the deadline, in case something blocks outside the checked waits.
    def on_alarm(signum, frame):
        raise Deadline()
    signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, args.timeout + 2)
    b = Browser(args.width, start + args.timeout)
    try:
        try:
            b.start()
            first, count = run_checks(b, args.page, args.width, args.screenshot)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            b.close()
    except Deadline:
        print(f"check_page: FAILED: timed out after {args.timeout:g} s", flush=True)
        return 1
    except Failure as e:
        print(f"check_page: FAILED: {e}", flush=True)
        return 1
    elapsed = time.monotonic() - start
    if first is not None:
        more = f" (and {count - 1} more)" if count > 1 else ""
        print(f"check_page: FAILED: {first}{more}", flush=True)
        return 1
    print(f"check_page: ok ({elapsed:.1f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
