#!/usr/bin/env python3
"""Writes the docs' bench tables from the bench JSON files in docs/: the still images'
(`mimic bench --cases`) and the depth video's (`mimic bench --sequences`).

The pages are README.md and docs/*.md (not the benches' own docs/bench_*.md). Each generated
block in a page sits between two HTML comments:

    <!-- table: KIND FILE[:MODE] ... -->
    ...generated, do not edit...
    <!-- /table -->

KIND says which table (see TABLES below); the files are docs/NAME.json, made by the ```sh
commands the pages show (`mimic bench ... -o out/NAME`: a command a reader copies writes into
out/, never into a tracked file; `--commands --into docs` gives them writing into docs/, which
scripts/docs.sh runs). FILE:MODE picks one transfer mode of a file ("fit", "displacement", ...);
without it, every mode.

    python3 scripts/readme_tables.py           # rewrite the pages' tables
    python3 scripts/readme_tables.py --check   # exit 1 with a diff if a page differs
    python3 scripts/readme_tables.py --commands [--into docs]   # the bench and picture commands
    python3 scripts/readme_tables.py [--check] --pages DIR      # the pages of a copy (tests):
                                                # DIR/README.md and DIR/docs/*.md; JSON stays ours

Standard library only (Debian's python3).
"""
import argparse
import difflib
import json
import re
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SEED = "ratio+crossing+laplacian"
BLOCK = re.compile(r"(<!-- table: (?P<spec>[^>]*?) -->\n)(?P<body>.*?)(<!-- /table -->)", re.S)

# What each bench setting is by default, to label a file by what it changed.
DEFAULTS = {"align": "rigid", "align_points": "auto", "iterations": 6, "radius": 0.0, "radius_edges": 1.5,
            "relax": 2.0, "step": "linear", "pull": "auto", "guard": True, "guard_rings": 2,
            "guard_once": False, "warm_start": True, "base_rings": 3, "base_noise": 0.0, "base_noise_seed": 1}
FLAGS = {"guard": "--no-guard", "guard_once": "--guard-once", "warm_start": "--no-warm-start"}
OPTION = {"iterations": "-k", "align_points": "--align-points"}


def load(path):
    try:
        return json.loads((ROOT / path).read_text())
    except (OSError, ValueError) as e:
        sys.exit(f"{path}: {e}; make it with the command shown beside its table (scripts/docs.sh makes them all)")


class Bench:
    def __init__(self, arg):
        path, _, mode = arg.partition(":")
        self.name = path
        data = load(path)
        self.settings = data.get("settings", {})
        self.baselines = data.get("baselines_mm", {})
        self.rows = [r for r in data["rows"] if "error" not in r]
        self.failed = [r for r in data["rows"] if "error" in r]
        if self.failed:
            sys.exit(f"{path}: {len(self.failed)} failed run(s); re-run the bench before tabulating it")
        self.runs = [r for r in self.rows if r["mode"] != "-" and (not mode or r["mode"] == mode)]
        if not self.runs:
            sys.exit(f"{arg}: no runs" + (f" with mode {mode}" if mode else ""))
        self.nothing = [r for r in self.rows if r["mode"] == "-"]

    def label(self, base=None):
        """The bench options that differ from the defaults (the seed pipeline included), e.g.
        `--pull point`; 'defaults' if none. With `base` (a Bench), those that differ from its."""
        parts = [p for p in self.options() if base is None or p not in base.options()]
        return "`" + " ".join(parts) + "`" if parts else "defaults"

    def options(self):
        parts = []
        for key, default in DEFAULTS.items():
            value = self.settings.get(key, default)
            if value == default or (key == "radius" and not value):
                continue
            if key in FLAGS:
                parts.append(FLAGS[key])
            elif key == "radius_edges" and self.settings.get("radius"):
                continue
            else:
                parts.append(f"{OPTION.get(key, '--' + key.replace('_', '-'))} {value:g}"
                             if isinstance(value, float) else f"{OPTION.get(key, '--' + key.replace('_', '-'))} {value}")
        pipelines = sorted({r["pipeline"] for r in self.runs})
        if pipelines != [SEED]:
            parts = [f"-p {p}" for p in pipelines] + parts
        modes = sorted({r["mode"] for r in self.runs})
        if modes != ["fit"]:
            parts += [f"--transfer {m}" for m in modes]
        return parts


def f2(x):
    return "–" if x is None else f"{x:.2f}"


def f0(x):
    return "–" if x is None else f"{x:.0f}"


def short(case):
    return re.sub(r"_A-id\d+_B-id\d+$", "", case)


def mean(values):
    values = list(values)
    return sum(values) / len(values) if values else None


def fit_rms(r):
    return r["fit"].get("rms_mm", r["transfer"].get("fit_rms_mm"))


def moving(r):
    return r["transfer"]["moving_mean_mm"]


def table(header, rows):
    out = "| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n"
    return out + "".join("| " + " | ".join(row) + " |\n" for row in rows)


def pipeline_label(r):
    p = r["pipeline"] + (" (seed)" if r["pipeline"] == SEED else "")
    return p if r["mode"] in ("fit", "-") else f"{p} => {r['mode']}"


def means(args):
    """Means per target kind and pipeline (and transfer mode), do nothing first; bold: the best
    of each error column and of the wall time per target kind, do nothing aside."""
    b = Bench(args[0])
    groups = {}
    for r in b.nothing + b.runs:
        groups.setdefault((r["target"], r["mode"] == "-", pipeline_label(r)), []).append(r)
    cols = [("transfer all", lambda r: r["transfer"]["mean_mm"], f2), ("transfer moving", moving, f2),
            ("fit all", lambda r: r["fit"]["mean_mm"], f2), ("fit rms", fit_rms, f2),
            ("new self-x", lambda r: r["transfer"]["self_intersections_introduced"], lambda x: f"{x:.0f}"),
            ("wall (ms)", lambda r: r["wall_ms"], f0)]
    kinds = sorted({k[0] for k in groups})
    values = {key: [mean(get(r) for r in rs) if name != "new self-x" else sum(get(r) for r in rs)
                    for name, get, _ in cols] for key, rs in groups.items()}
    rows = []
    for kind in kinds:
        keys = [k for k in groups if k[0] == kind]
        keys.sort(key=lambda k: (not k[1], list(groups).index(k)))
        runs = [k for k in keys if not k[1]]
        for key in keys:
            cells = [kind, "do-nothing" if key[1] else key[2]]
            for c, (name, _, fmt) in enumerate(cols):
                v = values[key][c]
                if key[1] and name == "wall (ms)":
                    cells.append("–")
                    continue
                text = fmt(v)
                if (not key[1] and len(runs) > 1 and name not in ("new self-x", "fit rms")
                        and v == min(values[k][c] for k in runs)):
                    text = f"**{text}**"
                cells.append(text)
            rows.append(cells)
    return table(["T", "pipeline"] + [c[0] for c in cols], rows)


def seed_cases(args):
    """One row per case and target: the fit and the transfer against doing nothing and the identity gap."""
    b = Bench(args[0])
    nothing = {(r["case"], r["target"]): r for r in b.nothing}
    rows = []
    for r in b.runs:
        n = nothing[(r["case"], r["target"])]
        gap = b.baselines.get(r["case"], {}).get("identity_gap_active", {}).get("mean")
        rows.append([short(r["case"]), r["target"], f"{f2(r['fit']['mean_mm'])} / {f2(n['fit']['mean_mm'])}",
                     f"{f2(moving(r))} / {f2(moving(n))} / {f2(gap)}",
                     str(r["transfer"]["self_intersections_introduced"]), str(r["transfer"]["flipped_triangles"]),
                     f0(r["wall_ms"])])
    return table(["case", "T", "fit all: seed / do-nothing (mm)",
                  "transfer moving: seed / do-nothing / identity gap (mm)", "new self-x", "flips", "wall (ms)"], rows)


def variants(args):
    """Means over every run of each file (all cases, clean and noisy), one row per file: the first
    labelled by the options it changed from the defaults, the others by those they changed from it."""
    rows, first = [], None
    for arg in args:
        b = Bench(arg)
        label = b.label(first)
        first = first or b
        by_kind = " / ".join(f2(mean(moving(r) for r in b.runs if r["target"] == k)) for k in ("clean", "noisy"))
        rows.append([label, str(len(b.runs)), f2(mean(r["fit"]["mean_mm"] for r in b.runs)),
                     f2(mean(fit_rms(r) for r in b.runs)), f2(mean(moving(r) for r in b.runs)), by_kind,
                     str(sum(r["transfer"]["flipped_triangles"] for r in b.runs)),
                     str(sum(r["transfer"]["self_intersections_introduced"] for r in b.runs)),
                     f0(mean(r["wall_ms"] for r in b.runs))])
    return table(["options", "runs", "fit all (mm)", "fit rms (mm)", "transfer moving (mm)",
                  "transfer moving, clean / noisy (mm)", "flips",
                  "new self-x", "wall (ms)"], rows)


def cases_compare(args):
    """Every case and target of two or more benches side by side: fit all and transfer moving."""
    benches = [Bench(a) for a in args]
    names = " / ".join(b.label() for b in benches)
    index = [{(r["case"], r["target"]): r for r in b.runs} for b in benches]
    rows = []
    for key in index[0]:
        rs = [ix.get(key) for ix in index]
        rows.append([short(key[0]), key[1], " / ".join(f2(r["fit"]["mean_mm"]) if r else "–" for r in rs),
                     " / ".join(f2(moving(r)) if r else "–" for r in rs)])
    rows.append(["mean", "", " / ".join(f2(mean(r["fit"]["mean_mm"] for r in b.runs)) for b in benches),
                 " / ".join(f2(mean(moving(r) for r in b.runs)) for b in benches)])
    return table(["case", "T", f"fit all: {names} (mm)", f"transfer moving: {names} (mm)"], rows)


def transfer(args):
    """Two fits against the baselines and the seed's single fit, moving vertices, per case."""
    b, seed = Bench(args[0]), Bench(args[1])
    modes = [m for m in dict.fromkeys(r["mode"] for r in b.runs) if m != "fit"]
    cell = {(r["case"], r["target"], r["mode"]): moving(r) for r in b.runs}
    seed_cell = {(r["case"], r["target"]): moving(r) for r in seed.runs}
    nothing = {r["case"]: moving(r) for r in b.nothing}
    cases = list(dict.fromkeys(r["case"] for r in b.runs))
    rows, sums, lows = [], {}, []

    def add(col, v):
        sums.setdefault(col, []).append(v)
        return v

    for c in cases:
        gap = b.baselines[c]["identity_gap_active"]["mean"]
        low = min(nothing[c], gap)
        lows.append(low)
        row = [short(c), f2(add(0, nothing[c])), f2(add(1, gap))]
        for i, m in enumerate(modes):
            pair = []
            for k, kind in enumerate(("clean", "noisy")):
                v = add((m, kind), cell[(c, kind, m)])
                pair.append(f"**{f2(v)}**" if v < low and i == 0 else f2(v))
            row.append(" / ".join(pair))
        row.append(f2(add("seed", seed_cell[(c, "clean")])))
        rows.append(row)
    row = ["mean", f2(mean(sums[0])), f2(mean(sums[1]))]
    for i, m in enumerate(modes):
        row.append(" / ".join(f"**{f2(v)}**" if v < mean(lows) and i == 0 else f2(v)
                              for v in (mean(sums[(m, kind)]) for kind in ("clean", "noisy"))))
    row.append(f2(mean(sums["seed"])))
    rows.append(row)
    header = ["case", "do nothing", "identity gap"] + [
        ("two fits => " if i == 0 else "=> ") + f"{m}, clean / noisy" for i, m in enumerate(modes)] + ["one fit (seed), clean"]
    return table(header, rows)


WORDS = {2: "two", 3: "three", 4: "four", 6: "six", 8: "eight", 10: "ten", 12: "twelve"}


def transfer_summary(args):
    """The prose under the two-fits table, from the same file: self-intersections, how many runs
    of each transfer mode beat both baselines of their case, and the means against half the
    lower baseline (the issue's bar)."""
    b = Bench(args[0])
    modes = [m for m in dict.fromkeys(r["mode"] for r in b.runs) if m != "fit"]
    nothing = {r["case"]: moving(r) for r in b.nothing}
    low = {c: min(nothing[c], b.baselines[c]["identity_gap_active"]["mean"]) for c in nothing}
    runs = {m: [r for r in b.runs if r["mode"] == m] for m in modes}
    selfx = sum(r["transfer"]["self_intersections_introduced"] for m in modes for r in runs[m])

    def beat(m):
        n, total = sum(moving(r) < low[r["case"]] for r in runs[m]), len(runs[m])
        return f"on **all {WORDS.get(total, total)}** runs" if n == total else f"on {n} of {total} runs"

    lower = mean(low.values())
    first = {k: mean(moving(r) for r in runs[modes[0]] if r["target"] == k) for k in ("clean", "noisy")}
    text = ("Bold marks a result below both baselines. " +
            ("No run introduced a self-intersection. " if selfx == 0 else f"{selfx} self-intersections were introduced. ") +
            f"Two fits with `{modes[0]}` beat both baselines {beat(modes[0])}, clean and noisy" +
            "".join(f", and `{m}` " + ("does so too" if beat(m) == beat(modes[0]) else beat(m)) for m in modes[1:]) +
            f". The lower baseline of each case averages {f2(lower)} mm over the {WORDS.get(len(low), len(low))}, "
            f"and half of it is {f2(lower / 2)}: the means, {f2(first['clean'])} (clean) and {f2(first['noisy'])} mm "
            f"(noisy), are {100 * first['clean'] / lower:.0f}% and {100 * first['noisy'] / lower:.0f}% of it.")
    return textwrap.fill(text, width=96) + "\n"


def phases(args):
    """Mean ms per phase of each file's runs (FILE:MODE), from the reports' totals, and the whole
    process's wall time and peak memory."""
    benches = [Bench(a) for a in args]
    keys = ["load", "align", "search", "filter", "deform", "guard", "measure", "transfer"]
    rows = [[k] + [f0(mean(r["ms"].get(k, 0.0) for r in b.runs)) for b in benches] for k in keys]
    rows.append(["sum of the phases"] + [f0(mean(sum(r["ms"].get(k, 0.0) for k in keys) for r in b.runs))
                                         for b in benches])
    rows.append(["whole process, wall"] + [f0(mean(r["wall_ms"] for r in b.runs)) for b in benches])
    rows.append(["peak memory (MB)"] + [f0(max(r["peak_mb"] for r in b.runs)) for b in benches])
    header = ["phase (ms)"] + [f"{b.name}" + (f" ({b.runs[0]['mode']})" if ":" in a else "")
                               for a, b in zip(args, benches)]
    return table(header, rows)


def scaling(args):
    """One fit against the mesh size, from `JSON=FILE bash scripts/bench_scaling.sh`: the whole
    process's wall time (and its ratio to the case's smallest mesh), peak memory, the phases."""
    rows, first = [], {}
    for r in load(args[0])["rows"]:
        base = first.setdefault(r["case"], r)
        rows.append([r["case"], f"{r['vertices']:,}", f2(r["wall_s"]), f"{r['wall_s'] / base['wall_s']:.1f}",
                     f0(r["peak_mb"])] + [f0(r["ms"].get(k, 0.0)) for k in ("load", "search", "deform", "guard")]
                    + [f2(r["fit_shape_face_mm"]), f2(r["fit_all_mm"]), f2(r["transfer_moving_mm"])])
    return table(["case", "vertices", "wall (s)", "× smallest", "peak (MB)", "load", "search", "deform", "guard",
                  "fit shape face (mm)", "fit all (mm)", "transfer moving (mm)"], rows)


def sequences(args):
    """One row per run of each `mimic bench --sequences` file, in the bench's own markdown layout
    (cli/bench_sequences.cpp writes the same table into NAME.md)."""
    rows = []
    for arg in args:
        data = load(arg)
        for r in data["rows"]:
            if "error" in r:
                sys.exit(f"{arg}: a failed run ({r['sequence']}, {r['bases']}); re-run the bench before tabulating it")
            rows.append([r["sequence"], r["depth"], r["bases"], f"`{r['variant']}`" if r["variant"] else "defaults",
                         str(r["frames"]), str(r["expressive_frames"]), f2(r["transfer_moving_mm"]),
                         f2(r["do_nothing_mm"]), f2(r["identity_gap_mm"]), f2(r["ratio_to_lower_baseline"]),
                         f"{100 * r['below_both_fraction']:.0f}%",
                         f"{r['jitter_mm']:.3f} / {r['jitter_truth_mm']:.3f}",
                         str(r["frames_with_new_self_intersections"]), f"{r['frames_per_second']:.1f}",
                         f"{r['wall_ms'] / 1000:.1f}", f0(r["peak_mb"])])
    return table(["sequence", "depth", "bases", "variant", "frames", "expressive", "transfer moving (mm)", "do nothing",
                  "identity gap", "ratio to lower baseline", "below both baselines", "jitter result / truth (mm)",
                  "frames with new self-x", "frames/s", "wall (s)", "peak (MB)"], rows)


def shape(args):
    """The fit's shape per case and target kind: mean distance to B's truth after the best
    similarity alignment, on the narrow face (and, in the mean rows, over every vertex), for doing
    nothing and each pipeline; then the self-intersections each introduced, summed."""
    b = Bench(args[0])
    pipes = list(dict.fromkeys(pipeline_label(r) for r in b.runs))
    cell = {}
    for r in b.nothing + b.runs:
        cell[(r["case"], r["target"], "do-nothing" if r["mode"] == "-" else pipeline_label(r))] = r
    cases = list(dict.fromkeys(r["case"] for r in b.rows))
    kinds = list(dict.fromkeys(r["target"] for r in b.rows))
    names = ["do-nothing"] + pipes
    face = lambda r: r["fit"]["shape"]["face_mean_mm"]
    rows = []
    for kind in kinds:
        for case in cases:
            rows.append([short(case), kind] + [f2(face(cell[(case, kind, n)])) for n in names])
    for kind in kinds:
        rs = {n: [cell[(c, kind, n)] for c in cases] for n in names}
        rows.append(["**mean, face**", kind] + [f2(mean(face(r) for r in rs[n])) for n in names])
        rows.append(["mean, all vertices", kind] + [f2(mean(r["fit"]["shape"]["all_mean_mm"] for r in rs[n])) for n in names])
        rows.append(["new self-x, summed", kind] + ["–"] + [
            f0(sum(r["transfer"]["self_intersections_introduced"] for r in rs[n])) for n in pipes])
    return table(["case", "T"] + [f"{n} (mm)" if n == "do-nothing" else f"`{n}` (mm)" for n in names], rows)


def shape_means(args):
    """Means over the clean targets of the fit's shape (all vertices, the narrow face) and of fit
    all: doing nothing (from the first file), then one row per file, labelled by its options; a
    file:MODE other than fit is the expression fit R1 of that transfer."""
    benches = [Bench(a) for a in args]
    clean = lambda rs: [r for r in rs if r["target"] == "clean"]
    def row(label, rs):
        return [label, f2(mean(r["fit"]["shape"]["all_mean_mm"] for r in rs)),
                f2(mean(r["fit"]["shape"]["face_mean_mm"] for r in rs)), f2(mean(r["fit"]["mean_mm"] for r in rs))]
    rows = [row("doing nothing (F)", clean(benches[0].nothing))]
    for b in benches:
        modes = sorted({r["mode"] for r in b.runs})
        label = b.label() + ("" if modes == ["fit"] else ": the expression fit R1")
        rows.append(row(f"`{b.name}`, {label}", clean(b.runs)))
    return table(["R", "fit shape, all (mm)", "fit shape, face (mm)", "fit all (mm)"], rows)


TABLES = {"shape": shape, "shape-means": shape_means, "means": means, "seed-cases": seed_cases, "variants": variants, "cases-compare": cases_compare,
          "transfer": transfer, "transfer-summary": transfer_summary, "phases": phases, "scaling": scaling, "sequences": sequences}


SH_BLOCK = re.compile(r"^ *```sh\n(.*?)^ *```", re.S | re.M)
# What a docs command writes: a bench file or a picture, into out/ where the pages show it.
WRITES = re.compile(r"(?:-o |JSON=)(out|docs)/(bench_[^\s;]+|img/[^\s;]+)")


def pages(root):
    """README.md, then docs/*.md by name, the benches' own docs/bench_*.md aside."""
    return [root / "README.md"] + sorted(p for p in (root / "docs").glob("*.md") if not p.name.startswith("bench_"))


def commands(text):
    """A page's shell blocks that write a bench file or a picture: the commands behind its tables."""
    return [b for b in SH_BLOCK.findall(text) if WRITES.search(b)]


def into(block, folder):
    """A command as shown (writing into out/) made to write its bench files and pictures into folder/."""
    return re.sub(r"(?<![\w/.])out/(bench_|img/)", folder + r"/\1", block)


def check_sources(texts):
    """Every bench file a table reads or the prose cites (docs/bench_NAME.json or .md) is written,
    as out/bench_NAME (`-o out/NAME`, or JSON=out/NAME.json), by a command some page shows; a loop
    variable ($s) stands for any value. A command shown that writes into docs/ is an error too."""
    outs, into_docs = [], []
    for text in texts.values():
        for block in commands(text):
            for m in WRITES.finditer(block):
                if m.group(1) == "docs":
                    into_docs.append(m.group(0))
                stem = re.escape("docs/" + m.group(2).removesuffix(".json"))
                outs.append(re.compile(re.sub(r"\\\$\w+", ".+", stem) + r"(\.json)?$"))
    used = []
    for text in texts.values():
        used += [arg.partition(":")[0] for m in BLOCK.finditer(text) for arg in m.group("spec").split()[1:]]
        used += re.findall(r"docs/bench_[\w.-]+?\.(?:json|md)\b", text)  # the prose's figures too
    missing = sorted({p for p in used if not any(o.match(p.removesuffix(".md")) for o in outs)})
    return missing, into_docs


def render(text, page):
    out, pos = [], 0
    for m in BLOCK.finditer(text):
        kind, *args = m.group("spec").split()
        if kind not in TABLES or not args:
            sys.exit(f"{page}: unknown table '{m.group('spec')}' (kinds: {', '.join(TABLES)})")
        out += [text[pos:m.start()], m.group(1), TABLES[kind](args), m.group(4)]
        pos = m.end()
    out.append(text[pos:])
    return "".join(out)


def main():
    parser = argparse.ArgumentParser(description="Writes the docs' bench tables from docs/*.json.")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 with a diff if a page differs")
    parser.add_argument("--pages", type=Path, default=ROOT,
                        help="the folder whose README.md and docs/*.md are the pages (default: the repository)")
    parser.add_argument("--commands", action="store_true",
                        help="print the pages' commands that make the bench files and pictures (scripts/docs.sh runs them)")
    parser.add_argument("--into", metavar="FOLDER",
                        help="with --commands: write the bench files and pictures into FOLDER (docs) instead of out/")
    opt = parser.parse_args()
    texts = {p: p.read_text() for p in pages(opt.pages)}
    if opt.commands:
        blocks = [b for text in texts.values() for b in commands(text)]
        print("\n".join(into(b, opt.into) if opt.into else b for b in blocks))
        return 0
    missing, into_docs = check_sources(texts)
    if into_docs:
        print(f"a command shown writes into docs/ ({', '.join(into_docs)}): commands write into out/; "
              f"scripts/docs.sh writes docs/", file=sys.stderr)
        return 1
    if missing:
        print(f"no command shown writes {', '.join(missing)} (a ```sh block with -o out/NAME)", file=sys.stderr)
        return 1
    differ = []
    for page, old in texts.items():
        new = render(old, page)
        if new == old:
            continue
        if not opt.check:
            page.write_text(new)
            continue
        name = str(page.relative_to(opt.pages))
        sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), new.splitlines(True), name,
                                                   f"{name} as scripts/readme_tables.py writes it"))
        differ.append(name)
    if differ:
        print(f"{', '.join(differ)}: tables differ from docs/*.json: run python3 scripts/readme_tables.py", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
