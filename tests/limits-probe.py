#!/usr/bin/env python3
"""The bounded-inputs check (docs/limits.md § "Measured"): every input that
once hung, aborted, ate memory or passed silently, given to a release
`budde` with a 30 s limit, its exit code, wall time and peak memory measured
(GNU time). Each case runs in a fresh copy of the project's maps/,
missions/ and schemas/.

    tests/limits-probe.py [BUDDE] [CASE ...]     print the table
    WRITE_DOCS=1 tests/limits-probe.py           also write it into docs/limits.md

A case passes when it exits with its expected code (1 for a bad input; 3
for a run stopped by its time limit; 141, SIGPIPE's, for a closed pipe),
within 1 s and 200 MB; the script exits 1 when any case does not. Needs
python3, GNU time (/usr/bin/time) and timeout."""
import json, os, re, shutil, struct, subprocess, sys, tempfile, time, zlib

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
args = sys.argv[1:]
BUDDE = os.path.abspath(args.pop(0)) if args and os.path.sep in args[0] else os.path.join(HERE, "target/release/budde")
ONLY = set(args)
TIME_LIMIT_S, MEMORY_LIMIT_MB = 1.0, 200
S = "maps/niguarda"
R = "missions/robots/yape.toml"
W = f"{S}/world.toml"
M = "missions/sites/niguarda/entrance-to-cardiology.toml"
V = ["validate"]
rows, failed = [], []


def fresh():
    d = tempfile.mkdtemp(prefix="budde-probe-")
    for x in ["maps", "missions", "schemas"]:
        shutil.copytree(os.path.join(HERE, x), os.path.join(d, x), symlinks=True)
    return d


def sub(path, old, new):
    t = open(path).read()
    assert old in t, (path, old)
    open(path, "w").write(t.replace(old, new, 1))


def run(name, d, argv, expect=1, shell=False, want=None):
    cmd = ["/usr/bin/time", "-f", "MEM %M", "timeout", "30"]
    cmd += ["bash", "-c", argv.replace("BUDDE", BUDDE)] if shell else [BUDDE] + argv
    t0 = time.time()
    p = subprocess.run(cmd, cwd=d, capture_output=True, text=True, errors="replace")
    dt = time.time() - t0
    mem = re.findall(r"MEM (\d+)", p.stderr)
    mem_mb = int(mem[-1]) / 1024 if mem else float("nan")
    lines = [l for l in (p.stderr + p.stdout).splitlines() if l.strip() and not l.startswith("MEM")]
    # The first error: miette's `×` line (file:line:column and the rule) or
    # an `error:` line; the validator's count line is not the error.
    at = next((i for i, l in enumerate(lines) if l.strip().startswith(("×", "error"))), 0)
    said = lines[at].strip().lstrip("×").strip() if lines else ""
    # miette wraps a message onto `│ …` lines.
    for l in lines[at + 1:]:
        if not l.strip().startswith("│") or len(l.strip()) < 2:
            break
        said += " " + l.strip().lstrip("│").strip()
    said = said.replace(d, ".").replace(tempfile.gettempdir(), "<tmp>")
    expect = expect if isinstance(expect, tuple) else (expect,)
    ok = p.returncode in expect and dt <= TIME_LIMIT_S and mem_mb <= MEMORY_LIMIT_MB
    if want is not None and not re.search(want, p.stdout + p.stderr):
        ok = False
    rows.append((name, p.returncode, " or ".join(map(str, expect)), dt, mem_mb, said[:120], ok))
    if not ok:
        failed.append(name)


cases = []


def case(f):
    cases.append(f)
    return f


@case
def gains_nan(d):
    t = open(f"{d}/{R}").read()
    t2 = re.sub(r"^k = \[[^\]]*\]", "k = [nan, nan, nan, nan, nan]", t, count=1, flags=re.M)
    assert t2 != t
    open(f"{d}/{R}", "w").write(t2)
    run("robot `k` gains NaN", d, V)


@case
def footprint(d):
    sub(f"{d}/{R}", "length_m = 0.6", "length_m = 1e6")
    run("footprint 1e6 m", d, V)


@case
def margin(d):
    sub(f"{d}/{S}/site.toml", "route_margin_m = 0.05", "route_margin_m = 1e9")
    run("`route_margin_m` 1e9", d, V)


@case
def resolution(d):
    p = f"{d}/{S}/navigability.yaml"
    t = re.sub(r"resolution: *[0-9.e-]+", "resolution: 1e-9", open(p).read())
    open(p, "w").write(t)
    run("map `resolution` 1e-9", d, V)


@case
def vertex(d):
    g = json.load(open(f"{d}/{S}/routes.geojson"))
    edge = next(f for f in g["features"] if f["geometry"]["type"] == "LineString")
    edge["geometry"]["coordinates"][1] = [1e9, 1e9]
    json.dump(g, open(f"{d}/{S}/routes.geojson", "w"))
    run("an edge vertex 1e9 m away", d, V)


@case
def crowd(d):
    sub(f"{d}/{W}", "count = 8", "count = 1000000")
    run("1e6 wanderers (validate)", d, V)
    run("1e6 wanderers (run)", d, ["run", M, "--max-time", "30"])


@case
def flow(d):
    sub(f"{d}/{W}", "rate_per_min = 6.0", "rate_per_min = 1e9")
    run("`flow_rate` 1e9 (validate)", d, V)
    run("`flow_rate` 1e9 (run)", d, ["run", M, "--max-time", "30"])


@case
def teleop(d):
    script = f"{S}/teleop/edge-00-0-1.toml"
    sub(f"{d}/{script}", "duration_s = 23.1", "duration_s = 1e7")
    run("teleop `duration_s` 1e7", d, ["validate", script])


@case
def max_time(d):
    run("`--max-time nan`", d, ["run", M, "--max-time", "nan"])
    run("`--max-time 0.5` (the summary's limit)", d, ["run", M, "--max-time", "0.5"], expect=3,
        want=r"time limit of 0\.5 s")


@case
def jobs(d):
    run("`batch --jobs 10000` (capped)", d,
        ["batch", "--missions", M, "--seeds", "1", "--jobs", "10000", "--max-time", "0.5"],
        expect=3, want=r"capped at the machine's \d+ cores")


@case
def columns(d):
    sub(f"{d}/{R}", "columns = 1800", "columns = 1e9")
    run("`columns = 1e9` (validate)", d, V)
    run("`columns = 1e9` (sim scan)", d, ["sim", "scan", "--site", S, "--at", "28,70,0"])


@case
def lasers(d):
    sub(f"{d}/{R}", "lasers = 16", "lasers = 4294967295")
    run("`lasers = 4294967295`", d, V)


@case
def urandom(d):
    run("`validate /dev/urandom`", d, ["validate", "/dev/urandom"])


@case
def png_huge(d):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 16, 6, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")
    open(f"{d}/{S}/navigability.png", "wb").write(png)
    run("a PNG header of 100000 × 100000 RGBA16", d, V)


@case
def dev_zero(d):
    run("`/dev/zero` as a mission", d, ["run", "/dev/zero"])
    run("`/dev/zero` as a profile", d, ["run", M, "--profile", "/dev/zero"])
    meta = {"rows": 16, "cols": 1800, "row_angles_deg": [-15 + 2 * i for i in range(16)],
            "col_angles_deg": [i * 0.2 for i in range(1800)], "pitch_deg": 0.0, "sensor_height_m": 1.0}
    json.dump(meta, open(f"{d}/meta.json", "w"))
    run("`/dev/zero` as perceive's range file", d,
        ["perceive", "--range-image", "/dev/zero", "--meta", "meta.json"])
    run("`/dev/zero` as a drive log (`budde replay`)", d, ["replay", M, "/dev/zero"])
    # A regular file is refused by its size, unread (1 TiB, sparse).
    with open(f"{d}/huge.mcap", "wb") as f:
        f.truncate(1 << 40)
    run("a 1 TiB file as a drive log", d, ["replay", M, "huge.mcap"])
    run("`/dev/zero` as perceive's metadata", d,
        ["perceive", "--range-image", "/dev/zero", "--meta", "/dev/zero"])


@case
def seeds(d):
    run("`batch --seeds 0..18446744073709551615`", d,
        ["batch", "--missions", M, "--seeds", "0..18446744073709551615", "--max-time", "1"])


@case
def nodes(d):
    feats = [{"type": "Feature", "properties": {"id": i},
              "geometry": {"type": "Point", "coordinates": [30.0 + (i % 1000) * 0.01, 72.0 + (i // 1000) * 0.01]}}
             for i in range(1_000_000)]
    json.dump({"type": "FeatureCollection", "features": feats}, open(f"{d}/{S}/routes.geojson", "w"))
    run("a route graph of 1 million nodes", d, V)


@case
def link_out(d):
    outside = tempfile.mkdtemp(prefix="budde-outside-")
    secret = os.path.join(outside, "secret.toml")
    open(secret, "w").write("SECRET_LINE = 1\n")
    os.remove(f"{d}/missions/profiles/blind.toml")
    os.symlink(secret, f"{d}/missions/profiles/blind.toml")
    run("a profile that links out of the tree", d, V)
    shutil.rmtree(outside, ignore_errors=True)


@case
def image_out(d):
    sub(f"{d}/{S}/navigability.yaml", 'image: "navigability.png"', "image: ../../../../etc/passwd")
    run("a map image `../..` outside the project", d, V)


@case
def gnss(d):
    sub(f"{d}/{S}/site.toml", "lat0_deg = 45.5106", "lat0_deg = nan")
    run("NaN in the GNSS datum", d, V)
    sub(f"{d}/{S}/site.toml", "lat0_deg = nan", "lat0_deg = 1000.0")
    run("latitude 1000°", d, V)


@case
def speed(d):
    sub(f"{d}/{R}", "speed_max_mps = 1.5", "speed_max_mps = 1e300")
    run("a speed of 1e300 m/s", d, V)


@case
def edge_polygon(d):
    t = open(f"{d}/{S}/routes.geojson").read()
    i = t.index('"LineString"')
    open(f"{d}/{S}/routes.geojson", "w").write(t[:i] + '"Polygon"' + t[i + 12:])
    run("an edge with a Polygon geometry", d, V)


@case
def language(d):
    sub(f"{d}/missions/profiles/blind.toml", 'language = "en"', 'language = ""')
    run("a profile with `language = \"\"`", d, V)


@case
def stops(d):
    sub(f"{d}/{M}", 'poi = "cardiology"', 'poi = "entrance"')
    run("a mission whose stop is its start", d, V)


@case
def many_stops(d):
    t = open(f"{d}/{M}").read() + '\n[[stops]]\npoi = "cardiology"\n[[stops]]\npoi = "entrance"\n' * 1000
    open(f"{d}/{M}", "w").write(t)
    run("2000 stops", d, V)


@case
def pipes(d):
    # A closed pipe ends the process quietly with a shell's SIGPIPE status,
    # 141, or 0 when everything fitted in the pipe before it closed.
    run("`validate | head -1` (ends quietly)", d, "BUDDE validate | head -1 >/dev/null; exit ${PIPESTATUS[0]}",
        expect=(0, 141), shell=True)
    run("`run --trace | head -3` (ends quietly)", d,
        f"BUDDE run {M} --trace | head -3 >/dev/null; exit ${{PIPESTATUS[0]}}", expect=(0, 141), shell=True)


@case
def dev_full(d):
    run("`--mcap /dev/full`", d, ["run", M, "--max-time", "5", "--mcap", "/dev/full"], want="not a regular file")


if not os.access(BUDDE, os.X_OK):
    sys.exit(f"build budde first (cargo build --release -p budde-tui), or name it: {sys.argv[0]} BUDDE")
for c in cases:
    if ONLY and c.__name__ not in ONLY:
        continue
    d = fresh()
    try:
        c(d)
    finally:
        shutil.rmtree(d, ignore_errors=True)

table = ["| input | exit (expected) | wall time | peak memory | what it said | within 1 s, 200 MB and as expected |",
         "|---|---|---|---|---|---|"]
for name, rc, expect, dt, mem, said, ok in rows:
    said = said.replace("|", "\\|").replace(HERE, ".")
    table.append(f"| {name} | {rc} ({expect}) | {dt:.2f} s | {mem:.0f} MB | {said} | {'yes' if ok else '**no**'} |")
print("\n".join(table))
if os.environ.get("WRITE_DOCS"):
    doc = os.path.join(HERE, "docs/limits.md")
    text = open(doc).read()
    begin, end = "<!-- limits-probe:begin -->", "<!-- limits-probe:end -->"
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    intro = (f"Written by `tests/limits-probe.py` ({len(rows)} inputs, a release build, "
             "each with a 30 s limit, its peak memory by GNU time). Do not edit by hand.\n\n")
    open(doc, "w").write(head + begin + "\n" + intro + "\n".join(table) + "\n" + end + tail)
    print("wrote", doc)
sys.exit(1 if failed else 0)
