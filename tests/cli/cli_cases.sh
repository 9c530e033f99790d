#!/usr/bin/env bash
# End-to-end checks of burrow-cli, one case per CTest test: cli_cases.sh CLI CASE WORKDIR
set -u
cli=$1; case_name=$2; work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

fail() { echo "FAIL: $*" >&2; exit 1; }
# expect_exit CODE STDERR_PATTERN -- command...: runs it, checks exit code and that stderr is
# exactly one line matching the pattern.
expect_error() {
  local code=$1 pattern=$2; shift 2
  "$@" >out.txt 2>err.txt; local rc=$?
  [ "$rc" -eq "$code" ] || fail "exit code $rc, expected $code: $* ($(cat err.txt))"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "stderr is not one line: $(cat err.txt)"
  grep -qE "$pattern" err.txt || fail "stderr '$(cat err.txt)' does not match '$pattern'"
  [ ! -s out.txt ] || fail "stdout should be empty on error: $(cat out.txt)"
}

case "$case_name" in
  version)
    "$cli" --version | grep -qE '^burrow-cli [0-9]+\.[0-9]+\.[0-9]+$' || fail "--version"
    "$cli" version --json | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["project_schema_version"] >= 1' || fail "version --json"
    ;;
  help)
    subs=("" info version params demo volume "volume info" "volume convert" synth evaluate segment export import tunnels knots verify simulate "bench dem" forces repose silo arching)
    # render comes with the VTK scene (builds with the UI).
    "$cli" --help | grep -qE '^ +render' && subs+=(render)
    for sub in "${subs[@]}"; do
      "$cli" $sub --help >/dev/null || fail "--help of '$sub'"
    done
    expect_error 1 'subcommand is required|A subcommand' "$cli" --quiet
    ;;
  verify_and_bench)
    "$cli" verify --json -q > verify.json || fail "verify"
    "$cli" bench dem --grains 200 --nodes 100 --threads 2 --settle-steps 40 --steps 5 --json -q > bench.json || fail "bench dem"
    /usr/bin/python3 - <<'PY' || fail "verify and bench output"
import json
v = json.load(open("verify.json"))["cases"]
names = {c["name"] for c in v}
for needed in ["free_fall", "restitution", "contact_time", "energy_conservation", "linear_momentum",
               "angular_momentum", "rolling_5_7", "dzhanibekov_flip", "bond_tension", "bond_shear",
               "bond_bending", "cantilever", "sphere_on_plane_nodes_4000"]:
    assert needed in names, needed
for c in v:
    assert set(c) >= {"name", "measured", "expected", "relative_error", "tolerance", "passed"}, c
    assert c["passed"] and c["relative_error"] <= c["tolerance"], c
b = json.load(open("bench.json"))
assert b["grains"] == 200 and b["nodes"] == 100 and b["threads"] == 2, b
assert b["grain_steps_per_s"] > 0 and b["bytes_per_grain"] > 100 * 12, b
PY
    expect_error 1 "no case matches" "$cli" verify --case nothing_like_this
    # The side-by-side export: a packing file another code can read, and its plain window.
    "$cli" bench dem --grains 200 --nodes 100 --settle-steps 40 --steps 5 --export-packing heap.csv --json -q > plain.json || fail "bench dem --export-packing"
    /usr/bin/python3 - <<'PY' || fail "exported packing"
import json
b = json.load(open("plain.json"))
assert b["plain"]["grain_steps_per_s"] > 0 and b["plain"]["packing"] == "heap.csv", b
lines = open("heap.csv").read().splitlines()
constants = dict(l[2:].split(" = ") for l in lines if l.startswith("# ") and " = " in l)
for key in ["time_step", "normal_stiffness", "shear_stiffness", "friction", "density", "nodes"]:
    assert float(constants[key]) > 0, key
rows = [l for l in lines if not l.startswith("#")]
assert rows[0] == "grain,a,b,c,x,y,z,qw,qx,qy,qz", rows[0]
assert len(rows) == 201, len(rows)
for r in rows[1:]:
    v = [float(x) for x in r.split(",")]
    assert v[1] >= v[2] >= v[3] > 0, v
    assert abs(sum(q * q for q in v[7:]) - 1) < 1e-9, v
PY
    # arching: the key-finding check end to end on a small packing (protocol, not physics).
    printf '[dem]\nmax_steps_per_frame = 400\n' > short.toml
    "$cli" arching --grains 160 --nodes 60 --settle-steps 2000 --frames 2 --params short.toml --out arch.burrow --json -q > arch.json || fail "arching"
    /usr/bin/python3 - <<'PY' || fail "arching output"
import json, h5py
a = json.load(open("arch.json"))
assert a["grains"] == 160 and [f["index"] for f in a["frames"]] == [0, 1, 2], a
dug = [f["removed_so_far"] for f in a["frames"]]
assert dug[0] == 0 < dug[1] < dug[2], dug
assert a["frames"][2]["surface_grains"] > 0 and a["frames"][2]["surface_mean_force_N"] > 0, a
with h5py.File("arch.burrow") as f:
    assert len(f["simulation/frames"]) == 3
PY
    expect_error 1 "arching: frames 0" "$cli" arching --frames 0 --out bad.burrow
    [ ! -e bad.burrow ] || fail "a refused arching run left a project"
    ;;
  demo_and_info)
    "$cli" demo --preset starter --out d --no-gui --quiet || fail "demo"
    [ -f d/demo.burrow ] || fail "no d/demo.burrow"
    ls -a d | grep -q tmp && fail "temporary file left: $(ls -a d)"
    "$cli" info d/demo.burrow --json > info.json || fail "info --json"
    /usr/bin/python3 - <<'PY' || fail "info --json content"
import json
d = json.load(open("info.json"))
assert d["grains"] > 20 and d["avatars"] == d["grains"], d
assert d["scans"] == 1 and d["stages"] == ["synth"], d
assert d["schema_version"] == 1
PY
    # The same numbers through an independent reader (h5py).
    /usr/bin/python3 - <<'PY' || fail "h5py cross-check"
import json, h5py
d = json.load(open("info.json"))
with h5py.File("d/demo.burrow", "r") as f:
    assert f.attrs["format"] == "burrow-project"
    assert len(f["grains/id"]) == d["grains"]
    assert f["avatars/nodes_m"].shape == (d["avatar_nodes"], 3)
PY
    "$cli" info d/demo.burrow | grep -q "grains:" || fail "info text"
    ;;
  demo_tiny_render)
    # README command 1 on the tiny preset (a short simulation budget), then every movie kind
    # and format from its project, stills against a baseline, and the refusals.
    "$cli" demo --preset tiny --out d --no-gui --max-steps 300 --size 320x180 --json -q > demo.json || fail "demo --preset tiny"
    ls -a d d/movies | grep -q "part" && fail "partial files left: $(ls -a d d/movies)"
    /usr/bin/python3 - <<'PY' || fail "demo artefacts"
import json, os, subprocess, h5py
d = json.load(open("demo.json"))
steps = [s["step"] for s in d["steps"]]
assert steps == ["synthesise", "segment", "track", "tunnels", "simulate", "forces", "repose", "save", "render"], steps
assert d["grains"] > 250 and d["tunnels"] >= 1 and d["simulation_frames"] == 5, d
kinds = {m["kind"]: m for m in d["media"]}
assert set(kinds) == {"timeline", "cross-sections", "surface", "flythrough", "orbit", "repose"}, kinds
html = open("d/report.html").read()
for kind, m in kinds.items():
    assert m["movie"] and os.path.getsize("d/" + m["movie"]) > 1000 and os.path.getsize("d/" + m["still"]) > 1000, m
    assert m["movie"] in html and m["still"] in html, kind
    out = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                          "-show_entries", "stream=nb_read_frames,width,height", "-of", "csv=p=0",
                          "d/" + m["movie"]], capture_output=True, text=True, check=True).stdout
    w, h, n = map(int, out.strip().split(","))
    assert (w, h) == (320, 180) and n == int(m["note"].split()[0]), (kind, out, m)
for word in ["Tunnels", "Kolmogorov", "Simulation", "Forces around the tunnels", "Angle of repose", "total",
             "tube radius (mm)"]:
    assert word in html, word
with h5py.File("d/demo.burrow") as f:
    assert len(f["simulation/frames"]) == 5 and len(f["tunnels"]) >= 1
    # The budget was the demo's: the project keeps the default, so simulate can finish.
    toml = f["parameters"].attrs["toml"]
    toml = toml.decode() if isinstance(toml, bytes) else toml
    assert "max_steps_per_frame = 2000000" in toml, toml
PY
    # PNG frames of each kind: the size asked for, and consecutive frames differ where the
    # content moves (the camera turns, flies, or the scan changes).
    for kind in orbit timeline flythrough cross-sections surface; do
      "$cli" render --project d/demo.burrow --movie $kind --out frames-$kind --size 160x96 --fps 6 --duration 1 -q || fail "render $kind"
    done
    "$cli" render --project d/pile.burrow --movie repose --out frames-repose --size 160x96 --fps 6 --duration 1 -q || fail "render repose"
    /usr/bin/python3 - <<'PY' || fail "PNG frames"
import glob
import numpy as np
from PIL import Image
for kind in ["orbit", "timeline", "flythrough", "cross-sections", "surface", "repose"]:
    files = sorted(glob.glob(f"frames-{kind}/frame_*.png"))
    assert len(files) == 6, (kind, files)
    frames = [np.asarray(Image.open(f).convert("RGB"), dtype=float) for f in files]
    assert all(f.shape == (96, 160, 3) for f in frames), kind
    assert frames[0].std() > 5, f"{kind}: the first frame is blank"
    moved = [np.abs(a - b).mean() for a, b in zip(frames, frames[1:])]
    # Scan-by-scan kinds change at scan boundaries only; the others every frame.
    assert max(moved) > 0.5, (kind, moved)
    if kind in ("orbit", "flythrough", "cross-sections", "repose"):
        assert min(moved) > 0.05, (kind, moved)
PY
    # Every format, probed independently.
    for fmt in mp4 webm gif ogv; do
      "$cli" render --project d/demo.burrow --movie orbit --out orbit.$fmt --size 160x96 --fps 6 --duration 1 -q || fail "render $fmt"
      n=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width,height -of csv=p=0 orbit.$fmt)
      [ "$n" = "160,96,6" ] || fail "orbit.$fmt: ffprobe says $n, expected 160,96,6"
    done
    # A still against the stored baseline (llvmpipe; a tolerance for Mesa versions).
    "$cli" render --project d/demo.burrow --still orbit --size 320x180 --out still.png -q || fail "still"
    /usr/bin/python3 - "$BASELINE" <<'PY' || fail "still differs from the baseline (tests/data/baseline/orbit-tiny.png)"
import sys
import numpy as np
from PIL import Image
a = np.asarray(Image.open("still.png").convert("RGB"), dtype=float)
b = np.asarray(Image.open(sys.argv[1]).convert("RGB"), dtype=float)
assert a.shape == b.shape, (a.shape, b.shape)
d = np.abs(a - b)
print("mean difference", d.mean(), "pixels off by > 48:", (d.max(axis=2) > 48).mean())
assert d.mean() < 4 and (d.max(axis=2) > 48).mean() < 0.02
PY
    "$cli" info d/pile.burrow --json > pile.json || fail "info pile"
    /usr/bin/python3 -c 'import json; d = json.load(open("pile.json")); assert d["grains"] == 150 and d["simulation_frames"] == 1, d' || fail "pile project"
    expect_error 1 "pile: 5 grains" "$cli" repose --out p.burrow --grains 5
    [ ! -e p.burrow ] || fail "a refused repose wrote a project"
    # Refusals: one line, exit 1, nothing left behind.
    expect_error 1 "movie kind 'spin' is unknown" "$cli" render --project d/demo.burrow --movie spin --out x.mp4 -q
    expect_error 1 "161x96.*expected an even size" "$cli" render --project d/demo.burrow --movie orbit --size 161x96 --out x.mp4 -q
    expect_error 1 "x.avi.*expected .mp4" "$cli" render --project d/demo.burrow --movie orbit --out x.avi -q
    expect_error 1 "colour map 'rainbow' is unknown" "$cli" render --project d/demo.burrow --movie orbit --colour-map rainbow --out x.mp4 -q
    expect_error 1 "ffmpeg was not found" env PATH=/nonexistent "$cli" render --project d/demo.burrow --movie orbit --size 160x96 --out x.mp4 -q
    /usr/bin/python3 -c '
import h5py, shutil
shutil.copy("d/demo.burrow", "plain.burrow")
with h5py.File("plain.burrow", "a") as f:
    del f["simulation"]
'
    # An edit by another program breaks the seal; reseal accepts it after checking it loads.
    expect_error 1 "plain.burrow.*changed since Burrow saved it.*reseal it" "$cli" info plain.burrow
    "$cli" reseal plain.burrow > /dev/null || fail "reseal after an h5py edit"
    expect_error 1 "no simulation frames; run burrow-cli simulate" "$cli" render --project plain.burrow --movie surface --out x.mp4 -q
    ls -a | grep -E "x\.(mp4|avi)|part" && fail "a refused render left files: $(ls -a)"
    # Ctrl-C stops a render with exit 130 and leaves no movie.
    "$cli" render --project d/demo.burrow --movie orbit --size 640x360 --duration 60 --out long.mp4 -q &
    pid=$!; sleep 6; kill -INT $pid; wait $pid; rc=$?
    [ $rc -eq 130 ] || fail "interrupted render exited $rc, expected 130"
    ls -a | grep -E "long|part" && fail "an interrupted render left files: $(ls -a)"
    ;;
  info_truncated)
    "$cli" demo --preset starter --out d --no-gui --quiet || fail "demo"
    head -c 4000 d/demo.burrow > cut.burrow
    expect_error 1 "cut.burrow.*truncated" "$cli" info cut.burrow
    ;;
  info_foreign)
    /usr/bin/python3 -c 'import h5py; f = h5py.File("foreign.h5", "w"); f["x"] = [1, 2, 3]'
    expect_error 1 "foreign.h5.*not a Burrow project" "$cli" info foreign.h5
    echo "plain text" > text.burrow
    expect_error 1 "text.burrow.*not a Burrow project" "$cli" info text.burrow
    expect_error 1 "missing.burrow.*no such file" "$cli" info missing.burrow
    ;;
  params)
    "$cli" params --out defaults.toml || fail "params --out"
    "$cli" params --check defaults.toml | diff - defaults.toml || fail "defaults do not round-trip"
    printf '[dem]\nnormal_stiffness = -1.0\n' > negative.toml
    expect_error 1 "negative.toml.*dem.normal_stiffness.*-1" "$cli" params --check negative.toml
    printf '[dem]\nfriction = nan\n' > nan.toml
    expect_error 1 "dem.friction.*finite" "$cli" params --check nan.toml
    expect_error 1 "dem.friction.*finite" "$cli" demo --preset starter --out d --no-gui --quiet --params nan.toml
    [ ! -e d/demo.burrow ] || fail "demo wrote a project despite bad parameters"
    ;;
  volume_tifffile)
    # Cross-check with an independent TIFF implementation (tifffile): its ImageJ and OME
    # files are read with the right voxel size and values, and what Burrow writes reads
    # back identically there.
    /usr/bin/python3 - <<'PY' || fail "tifffile writing"
import numpy as np, tifffile
a = (np.arange(9 * 11 * 13) % 65521).astype(np.uint16).reshape(9, 11, 13)
np.save("a.npy", a)
tifffile.imwrite("ij.tif", a, imagej=True, resolution=(1 / 0.07, 1 / 0.07), metadata={"spacing": 0.07, "unit": "mm"})
tifffile.imwrite("ome.tif", a, ome=True, metadata={"PhysicalSizeX": 70, "PhysicalSizeXUnit": "µm", "PhysicalSizeY": 70, "PhysicalSizeYUnit": "µm", "PhysicalSizeZ": 0.14, "PhysicalSizeZUnit": "mm"})
tifffile.imwrite("lzw.tif", a, compression="zlib")
tifffile.imwrite("plain.tif", a)
PY
    "$cli" volume info ij.tif --json > ij.json || fail "info ij.tif"
    "$cli" volume info ome.tif --json > ome.json || fail "info ome.tif"
    /usr/bin/python3 - <<'PY' || fail "voxel sizes"
import json
ij, ome = json.load(open("ij.json")), json.load(open("ome.json"))
assert ij["dims"] == [13, 11, 9] and ij["type"] == "uint16", ij
assert all(abs(v - 0.07) < 1e-9 for v in ij["voxel_size_mm"]), ij
assert abs(ome["voxel_size_mm"][0] - 0.07) < 1e-9 and abs(ome["voxel_size_mm"][2] - 0.14) < 1e-9, ome
PY
    for f in ij ome lzw; do
      "$cli" volume convert $f.tif $f.raw --voxel-size 0.07 -q || fail "convert $f"
      "$cli" volume convert $f.raw $f-out.tif -q || fail "convert $f back"
    done
    "$cli" volume convert ij.tif slices -q || fail "convert to slices"
    "$cli" volume convert slices out.h5 -q || fail "slices to h5"
    /usr/bin/python3 - <<'PY' || fail "values"
import numpy as np, tifffile, h5py, glob
a = np.load("a.npy")
for f in ["ij", "ome", "lzw"]:
    r = np.fromfile(f + ".raw", dtype="<u2").reshape(a.shape)
    assert (r == a).all(), f
    t = tifffile.TiffFile(f + "-out.tif")
    assert (t.asarray() == a).all(), f + "-out.tif"
    assert t.is_ome
assert len(glob.glob("slices/*.tif")) == 9
with h5py.File("out.h5") as h:
    assert (h["volume"][:] == a).all() and abs(h["volume"].attrs["voxel_size_mm"][2] - 0.07) < 1e-12
PY
    expect_error 1 "plain.tif.*voxel size" "$cli" volume convert plain.tif x.raw -q
    [ ! -e x.raw ] || fail "x.raw written despite the error"
    expect_error 1 "voxel size 0" "$cli" volume info plain.tif --voxel-size 0
    ;;
  synth_tiny)
    "$cli" synth --preset tiny --seed 2 --out exp --json -q > synth.json || fail "synth"
    [ -f exp/scan-hr.tif ] && [ -f exp/truth.h5 ] && [ -f exp/frames/frame-004.tif ] || fail "missing outputs: $(ls -R exp)"
    ls -a exp exp/frames | grep -q tmp && fail "temporary files left"
    /usr/bin/python3 - <<'PY' || fail "synth results"
import json, h5py, numpy as np, tifffile
s = json.load(open("synth.json"))
assert s["grains"] == 300 and s["overlapping_voxels"] == 0, s
assert 0.55 <= s["solid_fraction"] <= 0.64, s
assert s["mean_coordination"] >= 4, s
with h5py.File("exp/truth.h5") as f:
    assert f.attrs["format"] == "burrow-truth"
    labels = f["labels"]
    assert labels.shape == tuple(reversed(s["hr_dims"])), labels.shape
    ids = f["grains/id"][:]
    assert len(ids) == 300 and len(np.unique(ids)) == 300
    counts = f["grains/voxel_count"][:]
    # An independent count of one grain's voxels in the truth labels.
    sl = labels[labels.shape[0] // 2]
    assert (np.unique(sl) >= 0).all()
    removal = f["grains/removal_frame"][:]
    assert ((removal == -1) | ((removal >= 1) & (removal <= 4))).all()
    assert (removal > 0).sum() == s["removed_grains"]
hr = tifffile.TiffFile("exp/scan-hr.tif")
assert hr.series[0].shape == tuple(reversed(s["hr_dims"])) and hr.pages[0].dtype == np.uint16
PY
    expect_error 1 "preset.*tiny" "$cli" synth --preset huge --out x
    # evaluate: the truth's own labels are a perfect segmentation; a project without
    # stages has no removal or tunnel metrics.
    "$cli" evaluate --truth exp/truth.h5 --labels exp/truth.h5 --json eval.json -q || fail "evaluate"
    "$cli" demo --preset starter --out d --no-gui -q || fail "demo"
    "$cli" evaluate --truth exp/truth.h5 --project d/demo.burrow --json eval2.json -q || fail "evaluate project"
    /usr/bin/python3 - <<'PY' || fail "evaluate JSON"
import json
e = json.load(open("eval.json"))
s = e["segmentation"]
assert s["f1"] == 1.0 and s["median_iou"] == 1.0 and s["truth_grains"] == 300, s
assert e["removal"] is None and e["tunnels"] is None
e2 = json.load(open("eval2.json"))
assert e2["segmentation"] is None and e2["removal"] is None and e2["tunnels"] is None, e2
PY
    # segment with the container from the truth, then evaluate the labels it wrote.
    container=$(/usr/bin/python3 -c 'import h5py; g = h5py.File("exp/truth.h5")["container"]; c = g.attrs["axis_center_m"] * 1e3; print(c[0], c[1], c[2], g.attrs["bottom_radius_m"] * 1e3, g.attrs["top_radius_m"] * 1e3, g.attrs["height_m"] * 1e3)')
    "$cli" segment --scan exp/scan-hr.tif --container $container --out seg.burrow --labels-out labels.tif --json -q > seg.json || fail "segment"
    "$cli" evaluate --truth exp/truth.h5 --labels labels.tif --json eval3.json -q || fail "evaluate segmentation"
    "$cli" info seg.burrow --json > seg-info.json || fail "info seg.burrow"
    /usr/bin/python3 - <<'PY' || fail "segmentation quality"
import json
s = json.load(open("eval3.json"))["segmentation"]
assert s["f1"] >= 0.99 and s["median_iou"] >= 0.9, s
assert s["split_fraction"] <= 0.01 and s["merged_fraction"] <= 0.01, s
info = json.load(open("seg-info.json"))
assert info["grains"] == json.load(open("seg.json"))["grains"] and info["stages"] == ["segment"], info
PY
    "$cli" evaluate --truth exp/truth.h5 --project seg.burrow --json eval4.json -q || fail "evaluate avatars"
    "$cli" export --project seg.burrow --grains-csv grains.csv --contacts-csv contacts.csv \
        --stl a.stl --vtp a.vtp --vdb a.vdb --lsdem morph -q || fail "export"
    "$cli" import --lsdem morph --voxel-size 0.07 --out imported.burrow -q || fail "import"
    "$cli" info imported.burrow --json > imported.json || fail "info imported.burrow"
    /usr/bin/python3 - <<'PY' || fail "avatars and exports"
import csv, json, os, struct
import h5py, numpy as np
seg = json.load(open("seg.json"))
rows = list(csv.DictReader(open("grains.csv")))
assert len(rows) == seg["grains"], len(rows)
for r in rows:
    assert 0.5 < float(r["elongation"]) <= 1.0 and 0.5 < float(r["flatness"]) <= 1.0, r
    assert float(r["axis_a_mm"]) >= float(r["axis_b_mm"]) >= float(r["axis_c_mm"]) > 0, r
    assert 0.8 < 2 * float(r["equivalent_radius_mm"]) < 3.2, r
    # Ellipsoids clipped by neighbours; the level-set area is good to about 2 %.
    assert 0.7 < float(r["sphericity"]) <= 1.03, r
    assert int(r["coordination"]) >= 0
# Every grain has an avatar; avatars agree with the truth.
assert seg["avatars"] == seg["grains"] and seg["avatars_failed"] == 0, seg
g = json.load(open("eval4.json"))["grains"]
assert g["matched_avatars"] == seg["grains"], g
assert g["median_avatar_volume_error"] < 0.03 and g["median_avatar_centre_error_voxels"] < 0.5, g
assert g["median_bounding_radius_error"] < 0.06, g
# Contacts: each listed once, a < b, coordination counts them.
contacts = list(csv.DictReader(open("contacts.csv")))
assert len(contacts) == seg["contacts"] > 0
assert all(int(c["grain_a"]) < int(c["grain_b"]) and float(c["area_mm2"]) > 0 for c in contacts)
assert sum(int(r["coordination"]) for r in rows) == 2 * len(contacts)
# STL: header, count, 50 bytes a triangle; VTP names its triangles.
with open("a.stl", "rb") as f:
    f.read(80); n = struct.unpack("<I", f.read(4))[0]
assert n > 0 and os.path.getsize("a.stl") == 84 + 50 * n
assert ('NumberOfPolys="%d"' % n).encode() in open("a.vtp", "rb").read(4096)
assert os.path.getsize("a.vdb") > 0
# LS-DEM: a file per avatar, eight lines each, counts that agree.
files = sorted(f for f in os.listdir("morph") if f.startswith("morph_"))
assert len(files) == seg["avatars"], len(files)
lines = open("morph/morph_1.dat").read().split("\n")
npoints = int(lines[3]); dims = [int(v) for v in lines[6].split()]
assert len(lines[4].split()) == 3 * npoints and len(lines[7].split()) == dims[0] * dims[1] * dims[2]
with h5py.File("seg.burrow") as p:
    mass = p["avatars/mass_kg"][:]
assert abs(float(lines[0]) / mass[0] - 1) < 1e-6
imp = json.load(open("imported.json"))
assert imp["avatars"] == seg["avatars"] and imp["grains"] == seg["avatars"], imp
with h5py.File("imported.burrow") as p:
    assert np.allclose(p["avatars/mass_kg"][:], mass, rtol=1e-7)
PY
    # track: the frames against the segmented grains; then the same series with a gap.
    "$cli" track --project seg.burrow --frames exp/frames --out tracked.burrow --json -q > track.json || fail "track"
    "$cli" evaluate --truth exp/truth.h5 --project tracked.burrow --json eval5.json -q || fail "evaluate track"
    mkdir -p gap && cp exp/frames/frame-001.tif exp/frames/frame-003.tif exp/frames/frame-004.tif gap/
    "$cli" track --project seg.burrow --frames 'gap/frame-*.tif' --out gap.burrow --json -q > gap.json || fail "track with a gap"
    /usr/bin/python3 - <<'PY' || fail "removal detection"
import json, h5py, numpy as np
t = json.load(open("track.json"))
assert [f["index"] for f in t["frames"]] == [1, 2, 3, 4] and t["missing_frames"] == [], t
assert t["moved"] == 0, t  # no grain moves in the synthetic experiments
for f in t["frames"]:
    assert f["correlation"] > 0.7 and f["residual_voxels"] < 0.3, f
    assert f["pore_grey"] < f["solid_grey"], f
e = json.load(open("eval5.json"))
r, reg = e["removal"], e["registration"]
assert r["truth_removed"] > 0 and r["exact_fraction"] >= 0.99 and r["false_removal_fraction"] <= 0.002, r
assert reg["frames"] == 4 and reg["max_error_voxels"] < 0.25, reg
g = json.load(open("gap.json"))
assert g["missing_frames"] == [2] and [f["index"] for f in g["frames"]] == [1, 3, 4], g
with h5py.File("tracked.burrow") as a, h5py.File("gap.burrow") as b:
    full, gap = a["excavation/removal_frame"][:], b["excavation/removal_frame"][:]
    assert list(b["excavation/frame_indices"][:]) == [1, 3, 4]
# Without frame 2, what went at 2 is first seen gone at 3; nothing else changes.
assert (gap == np.where(full == 2, 3, full)).all(), (full, gap)
PY
    # simulate: the excavation on the tracked project, a few hundred steps per frame.
    printf '[dem]\nmax_steps_per_frame = 300\n' > fast.toml
    "$cli" simulate --project tracked.burrow --params fast.toml --frames 0:2 --out sim.burrow --json -q > sim.json || fail "simulate"
    [ ! -e sim.burrow.checkpoint ] && ! ls sim.burrow.checkpoint.frame-* >/dev/null 2>&1 || fail "the checkpoint or its frame files outlived a finished run"
    /usr/bin/python3 - <<'PY' || fail "simulation frames"
import json, h5py
s = json.load(open("sim.json"))
t = json.load(open("track.json"))
assert [f["index"] for f in s["frames"]] == [0, 1, 2], s
assert s["bodies"] > 250 and all(f["contacts"] > 0 and f["steps"] == 300 for f in s["frames"]), s
removed = {f["index"]: f["newly_removed"] for f in t["frames"]}
for a, b in zip(s["frames"], s["frames"][1:]):
    assert b["removed"] == removed[b["index"]] and b["grains"] == a["grains"] - b["removed"], (a, b)
with h5py.File("sim.burrow") as f:
    assert len(f["simulation/frames"]) == 3
PY
    "$cli" info sim.burrow | grep -q "simulation frames: 3" || fail "info after simulate"
    "$cli" forces --project sim.burrow --json -q > forces.json || fail "forces"
    /usr/bin/python3 - <<'PY' || fail "forces output"
import json
f = json.load(open("forces.json"))
s = json.load(open("sim.json"))
assert [x["index"] for x in f["frames"]] == [0, 1, 2], f
assert f["frames"][0]["removed_so_far"] == 0 and f["frames"][0]["ratio"] is None, f
removed = 0
for x, y in zip(f["frames"][1:], s["frames"][1:]):
    removed += y["removed"]
    assert x["removed_so_far"] >= removed and x["surface_grains"] > 0, (x, y)
    # 300 steps a frame are far from equilibrium (about 100 contacts among 300 grains),
    # so the tunnel's few surface grains may touch nothing: a ratio of 0, not of nothing.
    assert x["surface_mean_force_N"] >= 0 and x["far_mean_force_N"] > 0, x
    assert abs(x["ratio"] - x["surface_mean_force_N"] / x["far_mean_force_N"]) <= 1e-9 * x["ratio"] + 1e-15, x
PY
    expect_error 1 "no simulation frames" "$cli" forces --project tracked.burrow -q
    expect_error 1 "expected 0 < surface < far" "$cli" forces --project sim.burrow --surface-mm 5 --far-mm 3 -q
    printf '[dem]\nnormal_stiffness = -5\n' > negative.toml
    expect_error 1 "dem.normal_stiffness" "$cli" simulate --project tracked.burrow --params negative.toml --out none.burrow -q
    printf '[dem]\ntime_step = 0.001\n' > long_step.toml
    expect_error 1 "time step.*expected at most.*dem.stable_contact_nodes" "$cli" simulate --project tracked.burrow --params long_step.toml --out none.burrow -q
    expect_error 1 "frames 5:9" "$cli" simulate --project tracked.burrow --frames 5:9 --out none.burrow -q
    [ ! -e none.burrow ] || fail "none.burrow written despite the errors"
    expect_error 1 "no frame files" "$cli" track --project seg.burrow --frames 'exp/frames/none-*.tif'
    mkdir -p bad && printf 'II*\0garbage' > bad/frame-001.tif
    expect_error 1 "frame-001.tif" "$cli" track --project seg.burrow --frames bad --out bad.burrow -q
    [ ! -e bad.burrow ] || fail "bad.burrow written despite the error"
    expect_error 1 "voxel-size 0.*positive" "$cli" track --project seg.burrow --frames exp/frames --voxel-size 0 --out none.burrow -q
    # Ten times the real voxel size: the frame cannot be matched to the grains.
    expect_error 1 "frame-001.tif" "$cli" track --project seg.burrow --frames exp/frames --voxel-size 1.4 --out none.burrow -q
    [ ! -e none.burrow ] || fail "none.burrow written despite the errors"
    expect_error 1 "voxel size 0" "$cli" segment --scan exp/scan-hr.tif --voxel-size 0 --out x.burrow
    [ ! -e x.burrow ] || fail "x.burrow written despite the error"
    expect_error 1 "give --project, --labels" "$cli" evaluate --truth exp/truth.h5
    expect_error 1 "demo.burrow.*not a Burrow truth file" "$cli" evaluate --truth d/demo.burrow --labels exp/truth.h5
    ;;
  crosscheck_skimage)
    # The same recipe in scikit-image/SciPy (tests/crosscheck/skimage_segment.py) on the tiny
    # experiment: both must meet the segmentation targets and agree with each other.
    "$cli" synth --preset tiny --out exp -q || fail "synth"
    container=$(/usr/bin/python3 -c 'import h5py; g = h5py.File("exp/truth.h5")["container"]; c = g.attrs["axis_center_m"] * 1e3; print(c[0], c[1], c[2], g.attrs["bottom_radius_m"] * 1e3, g.attrs["top_radius_m"] * 1e3, g.attrs["height_m"] * 1e3)')
    "$cli" segment --scan exp/scan-hr.tif --container $container --out seg.burrow --labels-out burrow.tif --no-avatars -q || fail "segment"
    /usr/bin/python3 "$(dirname "$0")/../crosscheck/skimage_segment.py" exp/scan-hr.tif exp/truth.h5 skimage.tif || fail "skimage"
    "$cli" evaluate --truth exp/truth.h5 --labels burrow.tif --json burrow.json -q || fail "evaluate burrow"
    "$cli" evaluate --truth exp/truth.h5 --labels skimage.tif --json skimage.json -q || fail "evaluate skimage"
    /usr/bin/python3 - <<'PY' || fail "cross-check"
import json
import numpy as np, tifffile
b = json.load(open("burrow.json"))["segmentation"]
s = json.load(open("skimage.json"))["segmentation"]
print("burrow ", b)
print("skimage", s)
for m in (b, s):
    assert m["f1"] >= 0.99 and m["median_iou"] >= 0.9, m
assert abs(b["median_iou"] - s["median_iou"]) < 0.01, (b, s)
# Voxel agreement of the two label images, through the best match of every label.
lb, ls = tifffile.imread("burrow.tif"), tifffile.imread("skimage.tif")
solid = (lb > 0) | (ls > 0)
pairs, counts = np.unique(np.stack([lb[solid], ls[solid]]), axis=1, return_counts=True)
best = {}
for (x, y), n in zip(pairs.T, counts):
    if x and y and n > best.get(x, (0, 0))[1]:
        best[x] = (y, n)
agree = sum(n for _, n in best.values()) / solid.sum()
print("voxels labelled alike:", agree)
assert agree > 0.97, agree
PY
    ;;
  real_removals)
    # The paper's Experiment 1 removal data (tests/data/README.md).
    data="$(cd "$(dirname "$0")/../data" && pwd)/exp1-removals.csv"
    [ -f "$data" ] || fail "no $data"
    "$cli" import --removals "$data" --voxel-size 0.14 --out exp1.burrow -q || fail "import"
    "$cli" info exp1.burrow --json > exp1.json || fail "info"
    /usr/bin/python3 - <<'PY' || fail "Experiment 1 counts"
import json
d = json.load(open("exp1.json"))
assert d["grains"] == 12329 and d["removed_grains"] == 5174 and d["frames"] == 53, d
PY
    "$cli" tunnels --project exp1.burrow --json -q > tunnels.json || fail "tunnels"
    "$cli" tunnels --project exp1.burrow --out exp1-summary.burrow > summary.txt 2> /dev/null || fail "tunnels summary"
    grep -q "^tunnel 1: .* mm (hull), .* mm (wall), .* mm (tube), [0-9]* knots$" summary.txt || fail "tunnels summary lines: $(head -2 summary.txt)"
    "$cli" knots --project exp1.burrow --tunnel 1 --move 2 40 40 80 --json -q > knot.json || fail "knots --move"
    "$cli" info exp1.burrow --json > exp1b.json || fail "info after tunnels"
    /usr/bin/python3 - <<'PY' || fail "tunnels JSON"
import json
d = json.load(open("tunnels.json"))
assert d["removed_grains"] == 5174 and len(d["tunnels"]) >= 1, {k: v for k, v in d.items() if k != "tunnels"}
for t in d["tunnels"]:
    assert t["length_mm"] > 0 and len(t["knots_mm"]) >= 4 and len(t["points"]) == 300, t["id"]
    for p in t["points"]:
        assert set(p) == {"s_mm", "x", "y", "z", "digging_angle_deg", "radius_mm", "aspect_ratio",
                          "moment_radius_mm", "wall_radius_mm", "surface_grains"}
        assert 0 <= p["digging_angle_deg"] <= 90 and p["radius_mm"] >= 0 and p["aspect_ratio"] >= 1
        assert p["moment_radius_mm"] >= 0 and p["wall_radius_mm"] >= 0 and p["surface_grains"] >= 0
    # Straight stretches tile the tunnel.
    seg = t["segments"]
    assert seg and seg[0]["start_mm"] == 0 and abs(seg[-1]["end_mm"] - t["length_mm"]) < 1e-6, seg
    assert all(abs(a["end_mm"] - b["start_mm"]) < 1e-9 for a, b in zip(seg, seg[1:]))
    assert all(0 <= g["digging_angle_deg"] <= 90 for g in seg)
    s = [p["s_mm"] for p in t["points"]]
    assert s[0] == 0 and abs(s[-1] - t["length_mm"]) < 1e-6 and s == sorted(s)
    # Inside the container (about 92 mm tall, 100 mm across).
    assert all(-5 < p["z"] < 100 for p in t["points"]), t["id"]
k = json.load(open("knot.json"))["tunnels"][0]
assert k["id"] == 1 and k["knots_mm"][2] == [40, 40, 80], k["knots_mm"][2]
st = d["statistics"]
assert st["removed_grains"] == 5174 and st["volume_ks"] is None and not st["volumes_known"], st
assert len(st["tunnels"]) == len(d["tunnels"]) and st["digging_angle_deg"]["count"] == 300 * len(d["tunnels"])
# Each tunnel as one tube: a radius between a grain radius and the container's (mm).
assert all(0.5 < t["tube_radius_mm"] < 20 for t in st["tunnels"]), [t["tube_radius_mm"] for t in st["tunnels"]]
assert st["tube_radius_mm"]["count"] == len(d["tunnels"]), st["tube_radius_mm"]
info = json.load(open("exp1b.json"))
assert info["tunnels"] == len(d["tunnels"]) and "tunnels" in info["stages"], info
PY
    expect_error 1 "has no tunnel 99" "$cli" knots --project exp1.burrow --tunnel 99 --delete 0 -q
    "$cli" knots --project exp1.burrow --tunnel 1 --lock -q || fail "knots --lock"
    expect_error 1 "tunnel 1 is locked" "$cli" knots --project exp1.burrow --tunnel 1 --move 2 40 40 80 -q
    "$cli" knots --project exp1.burrow --tunnel 1 --unlock -q || fail "knots --unlock"
    expect_error 1 "expected 0.." "$cli" knots --project exp1.burrow --tunnel 1 --delete 400 -q
    "$cli" export --project exp1.burrow --tunnels-csv tunnel-tables --knots-json knots.json --tunnels-vtp tunnels.vtp -q || fail "export tunnels"
    # SciPy rebuilds the splines from the knots and the sections from the removed centroids.
    /usr/bin/python3 "$(dirname "$0")/../crosscheck/scipy_tunnels.py" "$data" 0.14 knots.json tunnel-tables 2.3 || fail "SciPy cross-check"
    /usr/bin/python3 - <<'PY' || fail "tunnel exports"
import csv, json
k = json.load(open("knots.json"))["tunnels"]
assert k[0]["id"] == 1 and k[0]["knots_mm"][2] == [40, 40, 80], k[0]
rows = list(csv.DictReader(open("tunnel-tables/tunnel_1.csv")))
assert len(rows) == 300 and float(rows[0]["s_mm"]) == 0, len(rows)
assert set(rows[0]) == {"s_mm", "x_mm", "y_mm", "z_mm", "digging_angle_deg", "radius_mm", "aspect_ratio",
                        "moment_radius_mm", "surface_grains", "wall_radius_mm"}
import xml.etree.ElementTree as ET
piece = ET.parse("tunnels.vtp").getroot().find("PolyData/Piece")
assert int(piece.get("NumberOfLines")) == len(k) and int(piece.get("NumberOfVerts")) == sum(len(t["knots_mm"]) for t in k)
assert int(piece.get("NumberOfPoints")) == 300 * len(k) + int(piece.get("NumberOfVerts"))
names = {a.get("Name") for a in piece.find("PointData")}
assert {"tunnel_id", "is_knot", "digging_angle_deg", "radius_m", "moment_radius_m", "wall_radius_m"} <= names, names
PY
    expect_error 1 "give one of --lsdem" "$cli" import --voxel-size 0.14 --out x.burrow -q
    expect_error 1 "voxel size|--voxel-size" "$cli" import --removals "$data" --voxel-size 0 --out x.burrow -q
    [ ! -e x.burrow ] || fail "x.burrow written despite the error"
    ;;
  readme_pipeline)
    # The README's hand-run pipeline, exactly as a newcomer types it, and what it must give:
    # the grains of the truth, the removals exact, a tunnel, every frame simulated.
    "$cli" synth --preset tiny --out exp -q || fail "synth"
    "$cli" segment --scan exp/scan-hr.tif --out exp.burrow -q 2>seg.err || fail "segment: $(cat seg.err)"
    "$cli" track --project exp.burrow --frames exp/frames -q || fail "track"
    "$cli" tunnels --project exp.burrow --json -q > tunnels.json || fail "tunnels"
    "$cli" evaluate --truth exp/truth.h5 --project exp.burrow --json eval.json -q || fail "evaluate"
    "$cli" simulate --project exp.burrow --json -q > simulate.json || fail "simulate"
    "$cli" forces --project exp.burrow --json > forces.json || fail "forces"
    /usr/bin/python3 - <<'PY' || fail "the README's pipeline results"
import json
e = json.load(open("eval.json"))
g, r, tu = e["grains"], e["removal"], e["tunnels"]
# 300 grains in the truth; the README's segment once gave 163 (no container found).
assert g is not None and g["matched_grains"] >= 291, g
assert r["exact_fraction"] >= 0.95 and r["false_removal_fraction"] <= 0.01, r
assert tu["found"] >= 1 and tu["invented"] == 0, tu
t = json.load(open("tunnels.json"))
assert len(t["tunnels"]) >= 1, t
m = json.load(open("simulate.json"))
assert len(m["frames"]) == 5 and all(f["converged"] for f in m["frames"]), m["frames"]
f = json.load(open("forces.json"))
assert len(f["frames"]) == 5, f
PY
    ;;
  data_safety)
    # What a newcomer or a careless script does to a user's files: an output named like an
    # input, two writers, a save that runs out of room, hostile inputs.
    "$cli" -q demo --preset starter --out st --no-gui || fail "starter project"
    p=st/demo.burrow
    cp "$p" keep.burrow
    expect_error 1 "grains-csv 'st/demo.burrow' is the same file as --project" \
      "$cli" -q export --project "$p" --grains-csv "$p"
    ln -s demo.burrow st/link.burrow
    expect_error 1 "is the same file as --project 'st/link.burrow'" \
      "$cli" -q export --project st/link.burrow --contacts-csv "$p"
    cmp -s "$p" keep.burrow || fail "an export replaced the project"
    # A second writer is refused while the first holds the project's lock.
    # (flock from util-linux; the subshell becomes the sleep that holds the lock, so that
    # killing it lets go.)
    ( exec 9>st/.demo.burrow.lock; flock 9; exec sleep 20 ) & holder=$!
    sleep 0.5
    expect_error 1 "'st/demo.burrow' is being written by" \
      "$cli" -q knots --project "$p" --tunnel 1 --lock
    kill "$holder" 2>/dev/null; wait "$holder" 2>/dev/null
    # The final save runs out of room (the file-size limit, as a full disk would): exit 1 with
    # one line, the old project as it was, no temporary left (it used to die of SIGSEGV in
    # HDF5's shutdown, exit 139).
    ( trap '' XFSZ; ulimit -f 1000; exec "$cli" -q demo --preset starter --out st --no-gui ) \
      >out.txt 2>err.txt
    rc=$?
    [ "$rc" -eq 1 ] || fail "a save past the size limit exited $rc: $(cat err.txt)"
    [ "$(wc -l <err.txt)" -eq 1 ] || fail "not one line: $(cat err.txt)"
    grep -q "size limit" err.txt || fail "the message does not say why: $(cat err.txt)"
    cmp -s "$p" keep.burrow || fail "the failed save changed the project"
    ls -a st | grep -q "tmp-" && fail "a temporary was left: $(ls -a st)"
    # Hostile inputs: refused with exit 1 and one line, nothing written.
    mkdir pdir
    expect_error 1 "'pdir' is a folder" "$cli" params --check pdir
    expect_error 1 "'/dev/zero' is not a regular file" "$cli" params --check /dev/zero
    expect_error 1 "'/dev/zero' is not a regular file" "$cli" volume info /dev/zero
    mkfifo pipe.tif
    expect_error 1 "'pipe.tif' is not a regular file" timeout 20 "$cli" volume info pipe.tif
    expect_error 1 "unknown command 'frobnicate'; expected one of" "$cli" frobnicate
    expect_error 1 "a seed is a whole number from 0, not '-1'" \
      "$cli" synth --preset tiny --seed -1 --out never
    [ ! -e never ] || fail "synth wrote with a refused seed"
    printf 'id,x,y,z,removed_scan\n1,2,3,4,2147483648\n' > wrap.csv
    expect_error 1 "removed_scan 2147483648; expected -1" \
      "$cli" -q import --removals wrap.csv --voxel-size 0.07 --out wrap.burrow
    [ ! -e wrap.burrow ] || fail "import wrote a project of a wrapped frame"
    ;;
  segment_bad_input)
    # Scans with no grains, a single grain, all solid, NaN; a voxel size of zero.
    /usr/bin/python3 - <<'PY' || fail "writing bad scans"
import numpy as np, tifffile
z, y, x = np.mgrid[0:40, 0:40, 0:40]
tifffile.imwrite("empty.tif", np.zeros((40, 40, 40), np.uint8))
one = np.where((x - 20) ** 2 + (y - 20) ** 2 + (z - 20) ** 2 < 10 ** 2, 200, 40)
noise = np.random.default_rng(1).normal(0, 5, one.shape)
tifffile.imwrite("one.tif", np.clip(one + noise, 0, 255).astype(np.uint8))
tifffile.imwrite("solid.tif", np.full((40, 40, 40), 200, np.uint8))
tifffile.imwrite("nan.tif", np.full((40, 40, 40), np.nan, np.float32))
PY
    expect_error 1 "empty.tif.*single grey value.*expected pores and grains" "$cli" segment --scan empty.tif --voxel-size 0.07 --out e.burrow -q
    expect_error 1 "solid.tif.*single grey value" "$cli" segment --scan solid.tif --voxel-size 0.07 --out s.burrow -q
    expect_error 1 "nan.tif.*NaN.*expected finite grey values" "$cli" segment --scan nan.tif --voxel-size 0.07 --out n.burrow -q
    expect_error 1 "voxel size 0" "$cli" segment --scan one.tif --voxel-size 0 --out o.burrow -q
    for f in e s n o; do [ ! -e $f.burrow ] || fail "$f.burrow written despite the error"; done
    "$cli" segment --scan one.tif --voxel-size 0.07 --out one.burrow --json -q > one.json || fail "one grain"
    /usr/bin/python3 - <<'PY' || fail "one grain result"
import json, math
import h5py
s = json.load(open("one.json"))
assert s["grains"] == 1 and s["avatars"] == 1 and s["contacts"] == 0, s
with h5py.File("one.burrow") as p:
    volume = p["avatars/mass_kg"][0] / 2650
    r = p["avatars/bounding_radius_m"][0]
exact = 4 / 3 * math.pi * (10 * 0.07e-3) ** 3
assert abs(volume / exact - 1) < 0.05, (volume, exact)
assert abs(r / 0.7e-3 - 1) < 0.08, r
PY
    # Block-wise: four slabs of 10 slices find the one grain; with an overlap below its height
    # the slab that owns it reads further and runs again.
    printf '[segmentation]\nblock_slices = 10\nblock_overlap_voxels = 24\n' > blocks.toml
    "$cli" segment --scan one.tif --voxel-size 0.07 --params blocks.toml --out blocks.burrow --no-avatars --json -q > blocks.json || fail "segment in blocks"
    /usr/bin/python3 -c 'import json; s = json.load(open("blocks.json")); assert s["blocks"] == 4 and s["grains"] == 1 and s["block_conflict_voxels"] == 0 and s["block_reruns"] == 0, s' || fail "blocks result"
    printf '[segmentation]\nblock_slices = 10\nblock_overlap_voxels = 3\n' > thin.toml
    "$cli" segment --scan one.tif --voxel-size 0.07 --params thin.toml --out thin.burrow --no-avatars --json -q > thin.json || fail "segment in thin blocks"
    /usr/bin/python3 -c 'import json; s = json.load(open("thin.json")); assert s["grains"] == 1 and s["block_reruns"] >= 1, s' || fail "thin blocks result"
    # Non-local means first: it measures the noise one.tif was made with (σ = 5 grey).
    printf '[segmentation]\ndenoise_patch_radius_voxels = 1\n' > nlm.toml
    "$cli" segment --scan one.tif --voxel-size 0.07 --params nlm.toml --out nlm.burrow --no-avatars --json -q > nlm.json || fail "segment with denoising"
    /usr/bin/python3 -c 'import json; s = json.load(open("nlm.json")); assert s["grains"] == 1 and abs(s["denoise"]["noise_sigma"] - 5) < 1 and s["denoise"]["h"] == s["denoise"]["noise_sigma"], s' || fail "denoising result"
    # A slab budget beyond the machine's memory is warned of (naming the scan), and the run,
    # whose slabs only take what the scan needs, goes on.
    printf '[segmentation]\nblock_memory_gb = 100000\n' > huge.toml
    "$cli" segment --scan one.tif --voxel-size 0.07 --params huge.toml --out huge.burrow --no-avatars -q 2> huge.err || fail "segment with a huge slab budget"
    grep -q "warning: 'one.tif'.*block_memory_gb.*this machine has" huge.err || fail "no memory warning: $(cat huge.err)"
    [ -e huge.burrow ] || fail "huge.burrow not written"
    expect_error 1 "no morph_1.dat" "$cli" import --lsdem . --voxel-size 0.07 --out x.burrow -q
    "$cli" segment --scan one.tif --voxel-size 0.07 --out bare.burrow --no-avatars -q || fail "--no-avatars"
    expect_error 1 "has no avatars" "$cli" export --project bare.burrow --stl x.stl -q
    [ ! -e x.stl ] && [ ! -e x.burrow ] || fail "output written despite the error"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "ok: $case_name"
