"""Self-contained HTML pages of a run, a sweep or a comparison.

usage: /usr/bin/python3 scripts/plot/report.py run RUN_DIR [--wait] -> RUN_DIR/report.html
       /usr/bin/python3 scripts/plot/report.py sweep SWEEP_DIR      -> SWEEP_DIR/sweep.html
       /usr/bin/python3 scripts/plot/report.py compare COMPARE_DIR  -> COMPARE_DIR/compare.html

With --wait (mrvs_run starts it beside the run) it imports what it needs, then reads one line from stdin
and writes the page on "go"; on anything else, or the end of its input, it exits without writing.

The pages open from file:// with no network: the stylesheet is inline, the PNG and SVG plots are embedded
(base64 data: URIs), the videos and the data files are referenced by relative path (keep them beside the page).
Every figure on a page is read from the folder's files (summary.json, scenario.yaml, sweep.csv, ...).
Exit status 0, or 2 with one line on stderr for bad input (no such folder, no summary.json for `run`).
"""
import base64
import csv
import html
import json
import math
import os
import sys
import tempfile
import urllib.parse

PROG = "report.py"

CSS = """
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
  margin: 0 auto; padding: 1.2em 2em 3em; max-width: 1180px; color: #1d2125; background: #fff;
  line-height: 1.4; font-size: 15px; }
h1 { font-size: 1.55em; margin: 0.2em 0 0.1em; }
h2 { font-size: 1.2em; margin: 1.6em 0 0.5em; padding-bottom: 0.2em; border-bottom: 1px solid #d8dde2; }
h3 { font-size: 1em; margin: 1.1em 0 0.3em; color: #39424b; }
.sub { color: #59636e; margin: 0 0 0.8em; font-size: 0.92em; }
.badge { display: inline-block; padding: 0.05em 0.55em; border-radius: 0.3em; font-size: 0.8em;
  font-weight: 600; vertical-align: 0.15em; color: #fff; }
.ok { background: #2d7d46; } .failed { background: #b3261e; } .unknown { background: #6b7580; }
.error { color: #b3261e; font-weight: 600; }
.note { color: #59636e; font-style: italic; }
table { border-collapse: collapse; margin: 0.3em 0 0.8em; font-size: 0.93em; }
th, td { padding: 0.22em 0.8em; border-bottom: 1px solid #e6e9ec; text-align: left; vertical-align: top; }
th { background: #f3f5f7; font-weight: 600; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.unit { color: #59636e; }
tr.failed td { background: #fdf0ef; }
.grid { display: flex; flex-wrap: wrap; gap: 0 2.5em; align-items: flex-start; }
figure { margin: 0.6em 0 1.2em; }
figure img { max-width: 100%; height: auto; border: 1px solid #e6e9ec; }
figure video { max-width: 100%; height: auto; background: #000; }
figcaption { color: #59636e; font-size: 0.88em; margin-top: 0.2em; }
.videos { display: flex; flex-wrap: wrap; gap: 1.2em; }
.videos figure { flex: 1 1 500px; margin: 0.3em 0; }
sup { line-height: 0; font-size: 0.75em; }
.scroll { overflow-x: auto; }
td.status { min-width: 14em; }
pre { background: #f6f8fa; padding: 0.6em 0.8em; overflow-x: auto; font-size: 0.85em; }
code, pre { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, "DejaVu Sans Mono", monospace; }
a { color: #0b5cad; }
ul.files { columns: 2; padding-left: 1.2em; }
details summary { cursor: pointer; color: #39424b; }
footer { margin-top: 2.5em; color: #8a949e; font-size: 0.8em; }
"""


class BadInput(Exception):
    pass


# --- small helpers -------------------------------------------------------------------------------------
def shown(x):
    """Text for a page: what is not UTF-8 (a name on disk, which Python holds as surrogates) as U+FFFD."""
    s = str(x)
    try:
        return s.encode("utf-8", "surrogateescape").decode("utf-8", "replace")
    except UnicodeEncodeError:  # surrogates that no byte gave
        return s.encode("utf-8", "replace").decode("utf-8")


def esc(x):
    return html.escape(shown(x), quote=True)


def href(rel):
    """A relative URL for a relative path (each segment percent-encoded, bytes that are not UTF-8 as they
    are on disk)."""
    def segment(part):
        try:
            return urllib.parse.quote(part.encode("utf-8", "surrogateescape"))
        except UnicodeEncodeError:
            return urllib.parse.quote(part.encode("utf-8", "replace"))
    return "/".join(segment(part) for part in rel.replace(os.sep, "/").split("/"))


def link(rel, text=None):
    return f'<a href="{href(rel)}">{esc(text if text is not None else rel)}</a>'


def fmt_num(v, sig=4):
    """A number for a table: integers as they are, others with `sig` significant digits."""
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "—"
        if math.isinf(v):
            return "∞" if v > 0 else "−∞"
        if v == 0:
            return "0"
        if v == int(v) and abs(v) < 1e15:
            return str(int(v))
        if 1e-4 <= abs(v) < 1e6:
            s = f"{v:.{sig}g}"
            if "e" not in s:
                return s.replace("-", "−")
        mant, exp = f"{v:.{sig - 1}e}".split("e")
        return f"{mant.replace('-', '−')}×10<sup>{int(exp)}</sup>"
    return esc(v)


def parse_number(text):
    """int or float for a CSV cell that is a number, else None."""
    t = text.strip()
    if not t:
        return None
    try:
        return int(t)
    except ValueError:
        pass
    try:
        return float(t)
    except ValueError:
        return None


def fmt_value(v):
    """A scenario value: numbers formatted, lists joined."""
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt_value(x) for x in v) + "]"
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return fmt_num(v, 6)
    if isinstance(v, bool):
        return "true" if v else "false"
    return esc(v)


def section(d, key):
    """d[key] when it is a mapping, else {}."""
    v = d.get(key) if isinstance(d, dict) else None
    return v if isinstance(v, dict) else {}


def get(d, *path, default=None):
    for key in path:
        if not isinstance(d, dict) or key not in d:
            return default
        d = d[key]
    return d


def scaled(v, factor):
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return v * factor
    return v


def size_text(n):
    for unit in ("B", "KB", "MB", "GB"):
        if n < 1024 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024.0


MAX_JSON_BYTES = 64 << 20  # as the C++ reader (io/json.h kMaxJsonFileBytes)


def read_json(path):
    try:
        if os.path.getsize(path) > MAX_JSON_BYTES:
            raise BadInput(f"cannot read {path}: more than {MAX_JSON_BYTES} bytes, the limit of this document")
        with open(path, encoding="utf-8", errors="replace") as f:  # shown text: odd bytes as U+FFFD
            return json.load(f)
    except FileNotFoundError:
        return None
    except RecursionError:
        raise BadInput(f"cannot read {path}: nested too deep")
    except (OSError, ValueError) as e:
        raise BadInput(f"cannot read {path}: {e}")


def png_figure(path, caption):
    """A PNG or SVG figure, embedded."""
    with open(path, "rb") as f:
        data = base64.b64encode(f.read()).decode("ascii")
    mime = "image/svg+xml" if path.lower().endswith(".svg") else "image/png"
    return (f'<figure><img src="data:{mime};base64,{data}" alt="{esc(caption)}">'
            f"<figcaption>{esc(caption)}</figcaption></figure>")


def pngs(folder, prefix=""):
    """PNG and SVG figures directly in folder, as paths relative to the page's folder."""
    try:
        names = sorted(n for n in os.listdir(folder) if n.lower().endswith((".png", ".svg"))
                       and os.path.isfile(os.path.join(folder, n)))
    except OSError:
        return []
    return [os.path.join(prefix, n) if prefix else n for n in names]


def table(header, rows, num_cols=None, row_classes=None):
    """header: list of cell html; rows: lists of cell html; num_cols: indices right-aligned."""
    num_cols = set(num_cols or ())
    out = ["<table><thead><tr>"]
    out += [f'<th class="num">{h}</th>' if i in num_cols else f"<th>{h}</th>" for i, h in enumerate(header)]
    out.append("</tr></thead><tbody>")
    for r, row in enumerate(rows):
        cls = row_classes[r] if row_classes and row_classes[r] else ""
        out.append(f'<tr class="{cls}">' if cls else "<tr>")
        out += [f'<td class="num">{c}</td>' if i in num_cols else f"<td>{c}</td>" for i, c in enumerate(row)]
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def page(title, body):
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{esc(title)}</title><style>{CSS}</style></head><body>\n{body}\n"
            "<footer>written by scripts/plot/report.py</footer></body></html>\n")


def write_atomic(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", errors="replace") as f:  # esc() made every shown text UTF-8
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def read_csv(path):
    try:
        with open(path, newline="", encoding="utf-8", errors="replace") as f:
            rows = [r for r in csv.reader(f) if r]
    except OSError as e:
        raise BadInput(f"cannot read {path}: {e}")
    if not rows:
        return [], []
    return rows[0], rows[1:]


def group_formatter(values):
    """One number format for a group of cells (a column, or a metric's row): scientific notation for all
    when any of them is tiny or huge, else 4 significant digits."""
    floats = [v for v in values if isinstance(v, float) and v != 0 and math.isfinite(v) and v != int(v)]
    sci = any(abs(v) < 1e-3 or abs(v) >= 1e6 for v in floats)

    def fmt(v):
        if sci and isinstance(v, float) and v != 0 and math.isfinite(v):
            mant, exp = f"{v:.3e}".split("e")
            return f"{mant.replace('-', '−')}×10<sup>{int(exp)}</sup>"
        return fmt_num(v)
    return fmt


def data_table(header, rows, link_cell=None, row_classes=None, extra=None, by_row=None):
    """A CSV as a table: number cells right-aligned, formatted alike per column (per row when by_row, the
    layout with one metric per row). link_cell(r, c, text) -> relative href or None (r = -1: the header);
    extra: (column index, header html, [cell html per row]) inserted as a column."""
    width = max([len(header)] + [len(r) for r in rows])
    header = header + [""] * (width - len(header))
    rows = [r + [""] * (width - len(r)) for r in rows]
    values = [[parse_number(x) for x in r] for r in rows]
    if by_row is None:
        by_row = header[0].strip().lower() in ("metric", "metrics", "figure", "key")
    if by_row:
        fmts = [group_formatter(vals[1:]) for vals in values]
        fmt_of = lambda r, c: fmts[r]  # noqa: E731
    else:
        fmts = [group_formatter([vals[c] for vals in values]) for c in range(width)]
        fmt_of = lambda r, c: fmts[c]  # noqa: E731
    numeric_col = [c > 0 and any(vals[c] is not None for vals in values)
                   and all(vals[c] is not None or not row[c].strip() for vals, row in zip(values, rows))
                   for c in range(width)]
    head = []
    for c, h in enumerate(header):
        target = link_cell(-1, c, h) if link_cell else None
        head.append((link(target, h) if target else esc(h), "num" if numeric_col[c] and not by_row else ""))
    body = []
    for r, row in enumerate(rows):
        cells = []
        for c, text in enumerate(row):
            target = link_cell(r, c, text) if link_cell else None
            v = values[r][c]
            if target:
                cells.append((link(target, text), ""))
            elif v is not None:
                cells.append((fmt_of(r, c)(v), "num"))
            else:
                cells.append((esc(text) if text.strip() else "—", "num" if numeric_col[c] else ""))
        body.append(cells)
    if extra:
        at, title, column = extra
        head.insert(at, (title, ""))
        for r, cell in enumerate(column):
            body[r].insert(at, (cell, "status"))
    out = ['<div class="scroll"><table><thead><tr>']
    out += [f'<th class="{cls}">{h}</th>' if cls else f"<th>{h}</th>" for h, cls in head]
    out.append("</tr></thead><tbody>")
    for r, cells in enumerate(body):
        cls = row_classes[r] if row_classes and row_classes[r] else ""
        out.append(f'<tr class="{cls}">' if cls else "<tr>")
        out += [f'<td class="{k}">{h}</td>' if k else f"<td>{h}</td>" for h, k in cells]
        out.append("</tr>")
    out.append("</tbody></table></div>")
    return "".join(out)


def files_section(folder, names):
    items = []
    for rel in names:
        p = os.path.join(folder, rel)
        if os.path.isfile(p):
            note = FILE_NOTES.get(rel.replace(os.sep, "/"))
            note = f"{note}, " if note else ""
            items.append(f"<li>{link(rel)} <span class=\"note\">{esc(note)}{size_text(os.path.getsize(p))}</span></li>")
    if not items:
        return "<p class=\"note\">no files</p>"
    return "<ul class=\"files\">" + "".join(items) + "</ul>"


def read_run_folder_json():
    with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "run_folder.json")) as f:
        return json.load(f)


def load_run_folder_table():
    """The table of a run folder's files (run_folder.json beside this script, which the C++ library embeds):
    {key: name}, {name: what} and the names in their order, the earlier versions' names with them."""
    table = read_run_folder_json()
    names = {e["key"]: e["name"] for e in table["run"]}
    notes = {e["name"]: e["what"] for e in table["run"] + table["earlier"]}
    order = [e["name"] for e in table["run"] if not e.get("folder")]
    return names, notes, order, [e["name"] for e in table["earlier"]]


def load_sweep_folder_table():
    """The table's "sweep" section (summary/sweep_folder.h): {key: name} of a sweep folder's files and of
    what a point's folder holds beside its run's, and {name: what} of the sweep folder's files."""
    table = read_run_folder_json()["sweep"]
    notes = {e["name"]: e["what"] for e in table["folder"] if not e.get("folder") and "{" not in e["name"]}
    return ({e["key"]: e["name"] for e in table["folder"]}, {e["key"]: e["name"] for e in table["point"]}, notes)


def load_compare_folder_table():
    """The table's "compare" section (summary/sweep_folder.h): {key: name} of a comparison's files."""
    return {e["key"]: e["name"] for e in read_run_folder_json()["compare"]["folder"]}


RUN_FILE, RUN_NOTES, RUN_ORDER, EARLIER_RUN_FILES = load_run_folder_table()
SWEEP_FILE, POINT_FILE, SWEEP_NOTES = load_sweep_folder_table()
COMPARE_FILE = load_compare_folder_table()
LINEAR = RUN_FILE["linear"]

PLOT_CAPTIONS = {n: RUN_NOTES[n] for n in (RUN_FILE["errors_figure"], RUN_FILE["errors_steady_figure"],
                                           "errors.png", "errors_steady.png")}
PLOT_CAPTIONS[LINEAR + "/errors.png"] = "the exact linear model alone (mrvs_analyze simulate)"

FILE_NOTES = {n: w for n, w in RUN_NOTES.items() if n not in PLOT_CAPTIONS}
FILE_NOTES.update({
    LINEAR + "/" + RUN_FILE["errors"]: "the exact linear model's errors",
    LINEAR + "/" + RUN_FILE["summary"]: "the exact linear model's figures",
    **SWEEP_NOTES,
    COMPARE_FILE["table"]: "the compared figures",
    COMPARE_FILE["summary"]: "the compared runs",
})


def images_section(folder, rels, missing_text):
    if not rels:
        return f'<p class="note">{esc(missing_text)}</p>'
    out = []
    for rel in rels:
        note = PLOT_CAPTIONS.get(rel.replace(os.sep, "/"))
        out.append(png_figure(os.path.join(folder, rel), f"{rel} — {note}" if note else rel))
    return "".join(out)


def raw_json(title, data):
    return (f"<details><summary>{esc(title)}</summary><pre>"
            f"{esc(json.dumps(data, indent=2))}</pre></details>")


# --- run -----------------------------------------------------------------------------------------------
def import_yaml():
    """PyYAML, or None. The apps start this script with -S, without the site module (its start is a good
    part of the interpreter's), so the system's site folders, where Debian's python3-yaml is, are added here
    first, as the site module would have added them."""
    try:
        import yaml
        return yaml
    except ImportError:
        if not sys.flags.no_site:
            return None
    import site
    site.main()
    try:
        import yaml
        return yaml
    except ImportError:
        return None


def load_scenario(run_dir):
    """(scenario dict or None, header comment lines, error text or None) from scenario.yaml."""
    path = os.path.join(run_dir, RUN_FILE["scenario"])
    if not os.path.isfile(path):
        return None, [], None
    try:
        with open(path, encoding="utf-8", errors="replace") as f:  # a folder's name in it may be any bytes
            text = f.read()
    except OSError as e:
        return None, [], f"cannot read scenario.yaml: {e}"
    comments = []
    for line in text.splitlines():
        if line.startswith("#"):
            comments.append(line[1:].strip())
        elif line.strip():
            break
    yaml = import_yaml()
    if yaml is None:
        return None, comments, "scenario.yaml not read: no yaml module (python3-yaml)"
    try:
        data = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))  # libyaml's when there
    except Exception as e:  # a broken file is stated on the page, not fatal
        return None, comments, f"scenario.yaml does not parse: {str(e).splitlines()[0]}"
    if not isinstance(data, dict):
        return None, comments, "scenario.yaml is not a mapping"
    return data, comments, None


def target_rows(t):
    rows = [("target type", get(t, "type"), "")]
    kind = get(t, "type")
    rows.append(("target period T", get(t, "period_sec"), "s"))
    if kind == "circle":
        rows.append(("target radius", scaled(get(t, "radius_m"), 1e3), "mm"))
    elif kind == "sine":
        rows.append(("target amplitude [x, y]", [scaled(a, 1e3) for a in get(t, "amplitude_m", default=[])]
                     if isinstance(get(t, "amplitude_m"), list) else scaled(get(t, "amplitude_m"), 1e3), "mm"))
        rows.append(("target order", get(t, "order", default=1), ""))
    elif kind == "harmonics":
        terms = get(t, "terms", default=[]) or []
        ks = [get(term, "k") for term in terms]
        amps = []
        for term in terms:
            a = get(term, "amplitude_m")
            if isinstance(a, list):
                amps += [abs(x) for x in a if isinstance(x, (int, float))]
        rows.append(("target harmonics k", ks, ""))
        if amps:
            rows.append(("largest term amplitude", max(amps) * 1e3, "mm"))
    elif get(t, "amplitude_m") is not None:
        rows.append(("target amplitude", scaled(get(t, "amplitude_m"), 1e3), "mm"))
    rows.append(("target centre", get(t, "center_m"), "m"))
    return rows


def scenario_rows(sc, summary):
    """(label, value, unit) rows; from scenario.yaml when given, else from summary.json."""
    timing = section(summary, "timing")
    if sc is not None:
        ty = get(sc, "timing", "output_period_sec")
        tu = get(sc, "timing", "input_period_sec")
        n = timing.get("N")
        if n is None and isinstance(ty, (int, float)) and isinstance(tu, (int, float)) and tu > 0:
            n = round(ty / tu)
        c = section(sc, "controller")
        cam = section(sc, "camera")
        rows = [
            ("Ty (camera frame)", scaled(ty, 1e3), "ms"),
            ("Tu (position command)", scaled(tu, 1e3), "ms"),
            ("Td (measurement delay)", scaled(get(sc, "timing", "measurement_delay_sec"), 1e3), "ms"),
            ("arm period", scaled(get(sc, "timing", "arm_period_sec"), 1e3), "ms"),
            ("N = Ty / Tu", n, ""),
            ("M", timing.get("M"), ""),
            ("ν (rejection points / Ty)", timing.get("nu"), ""),
            ("controller", c.get("type"), ""),
            ("harmonics k", c.get("harmonics"), ""),
            ("constant term", c.get("include_constant"), ""),
            ("T0 (base period)", c.get("base_period_sec"), "s"),
        ]
        if c.get("type") == "multirate_feedforward_repetitive":
            rows.append(("t0 (switch time)", c.get("switch_time_sec"), "s"))
        rows += target_rows(section(sc, "target"))
        w, h = cam.get("width_px"), cam.get("height_px")
        rows += [
            ("camera", f"{w} × {h}" if w is not None and h is not None else None, "px"),
            ("focal length", cam.get("focal_px"), "px"),
            ("image noise σ", cam.get("noise_stddev"), "grey levels"),
            ("image blur σ", cam.get("blur_sigma_px") or None, "px"),
            ("feature backend", get(sc, "feature", "backend"), ""),
            ("plant model", get(sc, "plant", "model"), ""),
            ("duration", get(sc, "duration_sec"), "s"),
            ("seed", get(sc, "seed"), ""),
        ]
        faults = section(sc, "faults")
        if faults.get("drop_frames"):
            rows.append(("dropped frames (faults)", faults.get("drop_frames"), ""))
        if faults.get("drop_every"):
            rows.append(("drop every n-th frame", faults.get("drop_every"), ""))
    else:
        rows = [
            ("Ty (camera frame)", scaled(timing.get("output_period_sec"), 1e3), "ms"),
            ("Tu (position command)", scaled(timing.get("input_period_sec"), 1e3), "ms"),
            ("Td (measurement delay)", scaled(timing.get("measurement_delay_sec"), 1e3), "ms"),
            ("arm period", scaled(timing.get("arm_period_sec"), 1e3), "ms"),
            ("N = Ty / Tu", timing.get("N"), ""),
            ("M", timing.get("M"), ""),
            ("ν (rejection points / Ty)", timing.get("nu"), ""),
            ("controller", summary.get("controller"), ""),
            ("T0 (base period)", timing.get("base_period_sec"), "s"),
            ("duration (simulated)", summary.get("simulated_sec"), "s"),
        ]
    return [r for r in rows if r[1] is not None and r[1] != ""]


def kv_table(rows, header=("", "value", "")):
    body = [[esc(label), fmt_value(v), f'<span class="unit">{esc(unit)}</span>'] for label, v, unit in rows]
    return table([esc(h) for h in header], body, {1})


def fig_table(rows, header):
    """rows: (label, [values...], unit), values already scaled; numbers right-aligned."""
    body = []
    for label, values, unit in rows:
        body.append([esc(label)] + [fmt_num(v) if not isinstance(v, str) else esc(v) for v in values]
                    + [f'<span class="unit">{esc(unit)}</span>'])
    return table([esc(h) for h in header], body, set(range(1, len(header) - 1)))


def present(rows):
    return [r for r in rows if any(v is not None for v in r[1])]


def bus_section(summary, cam):
    parts = ["<h3>Bus and health</h3>"]
    bus = present([
        ("bad messages", [summary.get("bad_messages"), cam.get("bad_messages")], ""),
        ("foreign messages", [summary.get("foreign_messages"), cam.get("foreign_messages")], ""),
        ("unsound answers / requests", [summary.get("unsound_answers"), cam.get("unsound_requests")], ""),
        ("unsound frames", [summary.get("unsound_frames"), None], ""),
        ("requests", [None, cam.get("requests")], ""),
        ("repeated requests", [None, cam.get("repeated_requests")], ""),
        ("frames rendered", [None, cam.get("frames_rendered")], ""),
        ("arm torque saturated steps", [summary.get("arm_torque_saturated_steps"), None], ""),
        ("arm near singular steps", [summary.get("arm_near_singular_steps"), None], ""),
        ("exit status", [get(summary, "exit_status", "controller"), get(summary, "exit_status", "camera")], ""),
    ])
    for who, d in (("controller", section(summary, "bad_messages_by_channel")),
                   ("camera", section(cam, "bad_messages_by_channel"))):
        for ch, count in d.items():
            bus.append((f"  bad on {ch}", [count, None] if who == "controller" else [None, count], ""))
    parts.append(fig_table([(lab, [("—" if v is None else v) for v in vals], u) for lab, vals, u in bus],
                           ("counter", "controller", "camera", "")))
    if cam and (cam.get("ok") is False or cam.get("error")):
        parts.append(f'<p class="error">camera: {esc(cam.get("error") or "not ok")}</p>')
    if summary.get("run_id") and cam.get("run_id") and summary["run_id"] != cam["run_id"]:
        parts.append(f'<p class="error">camera run id {esc(cam["run_id"])} differs from {esc(summary["run_id"])}</p>')
    return "".join(parts)


def run_header(run_dir, summary, sc):
    """The page's heading: the scenario and controller, complete or failed and why, which run."""
    parts = []
    name = summary.get("scenario") or get(sc, "name") or os.path.basename(os.path.abspath(run_dir))
    controller = summary.get("controller") or get(sc, "controller", "type") or "?"
    complete = summary.get("complete") is True
    err = summary.get("error") or ""
    badge = '<span class="badge ok">complete</span>' if complete else '<span class="badge failed">FAILED</span>'
    if "complete" not in summary:
        badge = '<span class="badge unknown">complete?</span>'
    parts.append(f"<h1>{esc(name)} — {esc(controller)} {badge}</h1>")
    if err:
        parts.append(f'<p class="error">error: {esc(err)}</p>')
    elif not complete and "complete" in summary:
        parts.append('<p class="error">the run did not complete (no error text in summary.json)</p>')
    sub = []
    for label, key in (("scenario file", "scenario_file"), ("run id", "run_id"), ("scenario hash", "scenario_hash")):
        if summary.get(key):
            sub.append(f"{label} <code>{esc(summary[key])}</code>")
    sub.append(f"folder <code>{esc(os.path.abspath(run_dir))}</code>")
    parts.append('<p class="sub">' + " · ".join(sub) + "</p>")
    return parts


def run_scenario_section(summary, sc, sc_comments, sc_error):
    """The resolved scenario, as read from scenario.yaml (else what summary.json says of it)."""
    parts = []
    # scenario
    parts.append("<h2>Scenario</h2>")
    if sc is not None:
        src = f"from {link('scenario.yaml')}"
    elif sc_error:
        src = f'<span class="error">{esc(sc_error)}</span>; from summary.json'
    else:
        src = "from summary.json (no scenario.yaml in this folder)"
    parts.append(f'<p class="note">{src}</p>')
    if sc_comments:
        parts.append("<pre>" + esc("\n".join(sc_comments)) + "</pre>")
    sc_rows = scenario_rows(sc, summary)
    if len(sc_rows) > 12:
        half = (len(sc_rows) + 1) // 2
        parts.append('<div class="grid"><div>' + kv_table(sc_rows[:half], ("key", "value", "unit")) + "</div><div>"
                     + kv_table(sc_rows[half:], ("key", "value", "unit")) + "</div></div>")
    else:
        parts.append(kv_table(sc_rows, ("key", "value", "unit")))
    return parts


def run_results_section(run_dir, summary, linear_summary, sc):
    """The run's figures beside the exact linear model's, the bus, the frames and the speed."""
    parts = []
    # results
    e = section(summary, "errors")
    lin = dict(section(linear_summary, "errors"))
    lin.update({k: v for k, v in section(summary, "linear").items() if isinstance(v, (int, float))})
    mm = 1e3

    def pair(key):
        return [scaled(e.get(key), mm), scaled(lin.get(key), mm)]

    parts.append("<h2>Results</h2>")
    window = get(linear_summary, "errors", "steady_window_sec")
    steady_label = "steady state"
    if isinstance(window, list) and len(window) == 2:
        steady_label = f"steady state ({fmt_num(window[0])}–{fmt_num(window[1])} s)"
    parts.append('<div class="grid"><div>')
    parts.append("<h3>Position error |p_WO − p_WC|: the run beside the exact linear model</h3>")
    rows = present([
        (f"{steady_label} RMS", pair("steady_rms_m"), "mm"),
        ("steady RMS x", pair("steady_rms_x_m"), "mm"),
        ("steady RMS y", pair("steady_rms_y_m"), "mm"),
        ("steady max", pair("steady_max_m"), "mm"),
        ("steady max at the rejection points", pair("steady_max_at_rejection_points_m"), "mm"),
    ])
    ratio = summary.get("steady_rms_vs_linear")
    if ratio is not None:
        rows.append(("steady RMS, run / linear", [ratio, None], "×"))
    rows += present([
        ("initial error", pair("initial_error_m"), "mm"),
        ("peak error", pair("peak_error_m"), "mm"),
        ("settle band", pair("settle_band_m"), "mm"),
        ("settle time (into the band)", [e.get("settle_time_sec"), lin.get("settle_time_sec")], "s"),
        ("switch instant", [e.get("switch_instant_sec"), lin.get("switch_instant_sec")], "s"),
        ("switch frame", [get(summary, "design", "switch_frame"), None], ""),
        ("error at the switch", pair("error_at_switch_m"), "mm"),
        ("peak after the switch", pair("peak_after_switch_m"), "mm"),
        ("settle time after the switch", [e.get("settle_after_switch_sec"), lin.get("settle_after_switch_sec")],
         "s"),
    ])
    parts.append(fig_table([(lab, [("—" if v is None else v) for v in vals], u) for lab, vals, u in rows],
                           ("figure", "run", "linear model", "unit")))
    if not section(summary, "linear") and not linear_summary:
        why = ("output.linear is off" if get(sc, "output", "linear") is False
               else 'no "linear" in summary.json, no linear/summary.json')
        parts.append(f'<p class="note">no linear model figures: {esc(why)}</p>')
    cam = summary.get("camera")
    if not isinstance(cam, dict):
        cam = read_json(os.path.join(run_dir, RUN_FILE["camera_summary"]))
    parts.append(bus_section(summary, cam if isinstance(cam, dict) else {}))
    parts.append("</div><div>")

    parts.append("<h3>Frames and measurement</h3>")
    frames = present([
        ("frames done / total", [f"{summary.get('frames_done', '?')} / {summary.get('frames_total', '?')}"]
         if "frames_done" in summary or "frames_total" in summary else [None], ""),
        ("valid", [summary.get("frames_valid")], ""),
        ("dropped", [summary.get("frames_dropped")], ""),
        ("invalid", [summary.get("frames_invalid")], ""),
        ("re-requested (retries)", [summary.get("frame_retries")], ""),
        ("feature error RMS", [summary.get("feature_error_rms_px")], "px"),
        ("feature error max", [summary.get("feature_error_max_px")], "px"),
        ("measurement error RMS", [scaled(summary.get("measurement_error_rms_m"), mm)], "mm"),
        ("estimator noise gain", [get(summary, "design", "estimator_noise_gain")], ""),
        ("estimator residual", [get(summary, "design", "estimator_residual")], ""),
    ])
    parts.append(fig_table(frames, ("figure", "value", "unit")))

    parts.append("<h3>Speed</h3>")
    speed = present([
        ("simulated", [summary.get("simulated_sec")], "s"),
        ("wall (controller loop)", [summary.get("wall_sec")], "s"),
        ("wall (whole run)", [summary.get("run_wall_sec")], "s"),
        ("× real time", [summary.get("realtime_factor")], "×"),
        ("paced to the wall clock", ["yes" if summary.get("realtime_paced") else "no"]
         if "realtime_paced" in summary else [None], ""),
        ("median frame", [summary.get("frame_wall_us")], "µs"),
        ("stages sum (medians)", [summary.get("stage_sum_median_us")], "µs"),
    ])
    for key, v in section(summary, "stage_median_us").items():
        label = key[:-3] if key.endswith("_us") else key
        speed.append((f"  median {label.replace('_', ' ')}", [v], "µs"))
    parts.append(fig_table(speed, ("figure", "value", "unit")))
    parts.append("</div></div>")
    return parts


def run_videos_section(run_dir, summary, sc):
    """Both videos, or why one is missing."""
    parts = []
    # videos
    written = summary.get("files")             # what the run says it wrote
    output = section(sc, "output")
    complete = summary.get("complete") is True
    parts.append("<h2>Videos</h2>")
    vids = []
    for fname, caption in ((RUN_FILE["camera_video"], "the camera's images, extracted centre marked"),
                           (RUN_FILE["world_video"], "the arm and the target")):
        caption = f"{fname} — {caption}"
        if os.path.isfile(os.path.join(run_dir, fname)):
            vids.append(f'<figure><video controls muted playsinline preload="auto" src="{href(fname)}"></video>'
                        f"<figcaption>{esc(caption)} · {link(fname, 'file')}</figcaption></figure>")
    if vids:
        parts.append('<div class="videos">' + "".join(vids) + "</div>")
    missing = [f for f in (RUN_FILE["camera_video"], RUN_FILE["world_video"])
               if not os.path.isfile(os.path.join(run_dir, f))]
    if missing:
        if output.get("video") is False:
            why = "output.video is off"
        elif sc is None and isinstance(written, list) and not any(f in written for f in missing):
            why = ("not written by the run (output.video off" + (", or the run failed)" if not complete else ")"))
        elif not complete:
            why = "the run failed before writing it"
        else:
            why = "not in this folder"
        parts.append(f'<p class="note">no video ({", ".join(missing)}): {esc(why)}</p>')
    return parts


def run_plots_section(run_dir, summary, sc):
    """The figures of the folder (and of linear/), or why there are none."""
    parts = []
    # plots
    written = summary.get("files")
    output = section(sc, "output")
    parts.append("<h2>Plots</h2>")
    plots = pngs(run_dir) + pngs(os.path.join(run_dir, LINEAR), LINEAR)
    if output.get("plots") is False:
        why = "no plots: output.plots is off"
    elif sc is None and isinstance(written, list) and not any(str(f).endswith((".png", ".svg")) for f in written):
        why = "no plots: none written by the run (output.plots off, or the run failed)"
    else:
        why = "no plots in this folder"
    parts.append(images_section(run_dir, plots, why))
    return parts


def run_files_section(run_dir, summary):
    """The folder's data files with what each holds, then summary.json as written."""
    parts = []
    # files
    parts.append("<h2>Files</h2>")
    data = (".csv", ".json", ".yaml", ".log", ".txt", ".lcm", ".mp4")  # figures and the page are shown above
    known = ([n for n in RUN_ORDER if n.endswith(data)] +
             [LINEAR + "/" + RUN_FILE[k] for k in ("errors", "summary")] + [n for n in EARLIER_RUN_FILES if n.endswith(data)])
    others = []
    for folder, prefix in ((run_dir, ""), (os.path.join(run_dir, LINEAR), LINEAR)):
        try:
            for n in sorted(os.listdir(folder)):
                rel = os.path.join(prefix, n) if prefix else n
                if (rel not in known and os.path.isfile(os.path.join(folder, n)) and not n.startswith(".")
                        and n.rsplit(".", 1)[-1].lower() in ("csv", "json", "yaml", "log", "txt", "lcm", "mp4")):
                    others.append(rel)
        except OSError:
            pass
    parts.append(files_section(run_dir, known + others))
    parts.append(raw_json("summary.json, as written", summary))
    return parts


def run_page(run_dir):
    summary = read_json(os.path.join(run_dir, RUN_FILE["summary"]))
    if summary is None:
        raise BadInput(f"no summary.json in {run_dir}")
    if not isinstance(summary, dict):
        raise BadInput(f"{os.path.join(run_dir, 'summary.json')} is not a JSON object")
    linear_summary = read_json(os.path.join(run_dir, LINEAR, RUN_FILE["summary"]))
    linear_summary = linear_summary if isinstance(linear_summary, dict) else {}
    sc, sc_comments, sc_error = load_scenario(run_dir)
    name = summary.get("scenario") or get(sc, "name") or os.path.basename(os.path.abspath(run_dir))
    controller = summary.get("controller") or get(sc, "controller", "type") or "?"
    parts = (run_header(run_dir, summary, sc) + run_scenario_section(summary, sc, sc_comments, sc_error)
             + run_results_section(run_dir, summary, linear_summary, sc) + run_videos_section(run_dir, summary, sc)
             + run_plots_section(run_dir, summary, sc) + run_files_section(run_dir, summary))
    write_atomic(os.path.join(run_dir, RUN_FILE["report"]), page(f"{name} — {controller}", "\n".join(parts)))
    return os.path.join(run_dir, RUN_FILE["report"])


# --- sweep and compare ---------------------------------------------------------------------------------
def write_point_pages(sweep_dir):
    """Each point's report.html, where it is missing or older than the point's run (its summary.json, or
    point.json for a run that left none): the points of a sweep run without their pages, which are made
    here, all in this one process."""
    root = os.path.join(sweep_dir, SWEEP_FILE["points"])
    names = sorted(os.listdir(root)) if os.path.isdir(root) else []
    for name in names:
        d = os.path.join(root, name)
        made = [os.path.join(d, f) for f in (RUN_FILE["summary"], POINT_FILE["status"])
                if os.path.isfile(os.path.join(d, f))]
        if not made:
            continue
        page_path = os.path.join(d, RUN_FILE["report"])
        if os.path.isfile(page_path) and os.path.getmtime(page_path) >= max(os.path.getmtime(f) for f in made):
            continue
        try:
            run_page(d)
        except (BadInput, OSError) as e:
            print(f"{PROG}: point {name}: no report.html: {e}", file=sys.stderr)


def sweep_page(sweep_dir):
    csv_path = os.path.join(sweep_dir, SWEEP_FILE["table"])
    meta = read_json(os.path.join(sweep_dir, SWEEP_FILE["plan"]))
    if not os.path.isfile(csv_path) and meta is None:
        raise BadInput(f"no {SWEEP_FILE['table']} or {SWEEP_FILE['plan']} in {sweep_dir}")
    header, rows = read_csv(csv_path) if os.path.isfile(csv_path) else (["point"], [])
    points = (meta or {}).get("points") if isinstance(meta, dict) else None
    points = [p for p in (points or []) if isinstance(p, dict)]
    in_csv = {r[0] for r in rows if r}
    for p in points:                            # points the CSV lacks (a failed point may have no row)
        if str(p.get("name")) not in in_csv:
            rows.append([str(p.get("name"))])

    write_point_pages(sweep_dir)
    # Each point's status as collect found it (sweep.json's "results"; the plan's "points" hold none).
    results = (meta or {}).get("results") if isinstance(meta, dict) else None
    by_result = {str(r.get("name")): r for r in (results if isinstance(results, list) else []) if isinstance(r, dict)}

    def status_of(name):
        r = by_result.get(name)
        return (str(r.get("status", "")), str(r.get("error") or "")) if r else ("", "")

    def link_cell(r, c, text):
        if r < 0 or c != 0:
            return None
        rel = os.path.join(SWEEP_FILE["points"], text, RUN_FILE["report"])
        return rel if text and os.path.isfile(os.path.join(sweep_dir, rel)) else None

    row_classes, status_cells = [], []
    for row in rows:
        st, er = status_of(row[0] if row else "")
        bad = st not in ("", "done") or bool(er)
        row_classes.append("failed" if bad else "")
        cell = esc(st) if st else "—"
        if er:
            cell += f' <span class="error">{esc(er)}</span>'
        elif bad:
            cell = f'<span class="error">{esc(st)}</span>'
        status_cells.append(cell)
    has_status_col = any(h.strip().lower() == "status" for h in header)
    extra = None if (has_status_col and not any(status_of(r[0])[1] for r in rows if r)) or not points \
        else (1, "status", status_cells)

    title = (meta or {}).get("name") if isinstance(meta, dict) and isinstance(meta.get("name"), str) else None
    title = title or os.path.basename(os.path.abspath(sweep_dir))
    done = sum(1 for p in points if status_of(str(p.get("name")))[0] == "done")
    parts = [f"<h1>Sweep: {esc(title)}</h1>"]
    sub = [f"{len(rows)} point{'s' if len(rows) != 1 else ''}"]
    if points:
        sub.append(f"{done} done")
        failed = len(points) - done
        if failed:
            sub.append(f'<span class="error">{failed} not done</span>')
    sub.append(f"folder <code>{esc(os.path.abspath(sweep_dir))}</code>")
    parts.append('<p class="sub">' + " · ".join(sub) + "</p>")
    parts.append("<h2>Points</h2>")
    if rows:
        parts.append(data_table(header, rows, link_cell, row_classes, extra))
    else:
        parts.append('<p class="note">no points</p>')
    if not os.path.isfile(csv_path):
        parts.append(f'<p class="note">no {SWEEP_FILE["table"]}: the table is built from {SWEEP_FILE["plan"]}</p>')
    parts.append("<h2>Plots</h2>")
    parts.append(images_section(sweep_dir, pngs(sweep_dir), "no plots in this folder"))
    parts.append("<h2>Files</h2>")
    parts.append(files_section(sweep_dir, [SWEEP_FILE["table"], SWEEP_FILE["plan"]]))
    if meta is not None:
        parts.append(raw_json(f"{SWEEP_FILE['plan']}, as written", meta))
    write_atomic(os.path.join(sweep_dir, SWEEP_FILE["page"]), page(f"Sweep: {title}", "\n".join(parts)))
    return os.path.join(sweep_dir, SWEEP_FILE["page"])


def compare_page(compare_dir):
    csv_path = os.path.join(compare_dir, COMPARE_FILE["table"])
    meta = read_json(os.path.join(compare_dir, COMPARE_FILE["summary"]))
    if not os.path.isfile(csv_path) and meta is None:
        raise BadInput(f"no {COMPARE_FILE['table']} or {COMPARE_FILE['summary']} in {compare_dir}")
    header, rows = read_csv(csv_path) if os.path.isfile(csv_path) else ([], [])
    runs = (meta or {}).get("runs") if isinstance(meta, dict) else None
    runs = [r for r in (runs or []) if isinstance(r, dict)]

    def report_of(run):
        """(relative path from compare_dir to the run's report.html or None, the run's folder)."""
        d = str(run.get("dir") or "")
        if not d:
            return None, d
        candidates = [d] if os.path.isabs(d) else [os.path.join(compare_dir, d), os.path.abspath(d)]
        for folder in candidates:
            rep = os.path.join(folder, RUN_FILE["report"])
            if os.path.isfile(rep):
                return os.path.relpath(rep, compare_dir), d
        return None, d

    reports = {str(r.get("label")): report_of(r)[0] for r in runs if r.get("label") is not None}

    def link_cell(r, c, text):
        if r < 0 and c == 0:
            return None
        return reports.get(text) if (r < 0 or c == 0) else None

    title = (meta or {}).get("name") if isinstance(meta, dict) and isinstance(meta.get("name"), str) else None
    title = title or os.path.basename(os.path.abspath(compare_dir))
    parts = [f"<h1>Compare: {esc(title)}</h1>",
             f'<p class="sub">{len(runs)} run{"s" if len(runs) != 1 else ""} · folder '
             f"<code>{esc(os.path.abspath(compare_dir))}</code></p>"]
    parts.append("<h2>Figures</h2>")
    if header or rows:
        parts.append(data_table(header, rows, link_cell))
    else:
        parts.append(f'<p class="note">no {COMPARE_FILE["table"]}</p>')
    if runs:
        parts.append("<h2>Runs</h2>")
        body = []
        for r in runs:
            rel, d = report_of(r)
            label = str(r.get("label", ""))
            body.append([link(rel, label) if rel else esc(label), f"<code>{esc(d)}</code>",
                         link(rel, "report") if rel else '<span class="note">no report.html</span>'])
        parts.append(table(["run", "folder", "page"], body))
    parts.append("<h2>Plots</h2>")
    parts.append(images_section(compare_dir, pngs(compare_dir), "no plots in this folder"))
    parts.append("<h2>Files</h2>")
    parts.append(files_section(compare_dir, [COMPARE_FILE["table"], COMPARE_FILE["summary"]]))
    if meta is not None:
        parts.append(raw_json(f"{COMPARE_FILE['summary']}, as written", meta))
    write_atomic(os.path.join(compare_dir, COMPARE_FILE["page"]), page(f"Compare: {title}", "\n".join(parts)))
    return os.path.join(compare_dir, COMPARE_FILE["page"])


def main(argv):
    kinds = {"run": run_page, "sweep": sweep_page, "compare": compare_page}
    if "--wait" in argv:
        # Started before the folder is complete (mrvs_run starts it beside the run): the imports first,
        # then the page on "go"; on anything else, or the end of the input, nothing is written.
        argv = [a for a in argv if a != "--wait"]
        import_yaml()  # imported now, used for scenario.yaml
        if sys.stdin.readline().strip() != "go":
            return 0
    if len(argv) != 3 or argv[1] not in kinds:
        print(f"{PROG}: usage: report.py run|sweep|compare DIR", file=sys.stderr)
        return 2
    folder = argv[2]
    if not os.path.isdir(folder):
        print(f"{PROG}: no such folder: {folder}", file=sys.stderr)
        return 2
    try:
        out = kinds[argv[1]](folder)
    except BadInput as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 1
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    rc = main(sys.argv)
    if "--wait" in sys.argv:
        # mrvs_run waits for this process's end: with the page written and closed, the interpreter's own
        # teardown (a third of the time from "go" to the end, the modules' objects freed one by one) is
        # left out.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)
    sys.exit(rc)
