"""Damaged logs (issue 18, items 12-13): how many frames the reader keeps, and whether a build still runs.

    python -m bench.bench_damaged_logs [--frames 120] [--n 40] [--no-write]

A simulated office log (as `mapper simulate` writes it: zstd chunks, a summary with a chunk index) is damaged
three ways, each at seeded random places: one flipped bit, a run of 64 zeroed bytes, and a cut (the file truncated).
For each copy the reader's frames are counted against the sound log's, and the frames that a perfect reader could
keep (every frame none of whose messages lies in a damaged chunk) are the bound. Every tenth copy is also built
(`mapper build --poses log --max-frames 20`, annotations): the build must exit 0, or 2 with one line when nothing is
left. Seed 18 is the development split, seed 1018 the held-back one. Writes the `bench_damaged_logs` section.
"""
from __future__ import annotations

import argparse
import os
import platform
import random
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _chunks(path: Path) -> list[tuple[int, int, int, int]]:
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        s = make_reader(f).get_summary()
    return sorted((c.chunk_start_offset, c.chunk_length, c.message_start_time, c.message_end_time)
                  for c in s.chunk_indexes)


def _frames_of(path: Path) -> tuple[list[int], str]:
    """Stamps the reader yields, and how it ended ('ok', 'refused: ...' for an input error, 'CRASH: ...')."""
    from mapper.ingest import LogReader
    from schemas import UserInputError

    try:
        r = LogReader(path)
        return [f.stamp_ns for f in r.frames()], "ok"
    except UserInputError as exc:
        return [], f"refused: {str(exc)[:60]}"
    except Exception as exc:   # noqa: BLE001  (what the benchmark counts)
        return [], f"CRASH: {type(exc).__name__}: {str(exc)[:60]}"


def damage(sound: Path, work: Path, *, n: int, seed: int, frames_all: list[int]) -> list[dict]:
    rng = random.Random(seed)
    data = sound.read_bytes()
    chunks = _chunks(sound)
    data_end = chunks[-1][0] + chunks[-1][1]
    rows = []
    for i in range(n):
        kind = ("bit", "zeros", "cut")[i % 3]
        b = bytearray(data)
        off = rng.randrange(len(data[:data_end]))
        if kind == "bit":
            b[off] ^= 1 << rng.randrange(8)
        elif kind == "zeros":
            b[off:off + 64] = bytes(len(b[off:off + 64]))
        else:
            b = b[:off]
        p = work / f"d{seed}-{i}.mcap"
        p.write_bytes(bytes(b))
        # The bound: frames whose stamp lies in no damaged chunk (for a cut: every chunk that ends before it).
        if kind == "cut":
            hit = [c for c in chunks if c[0] + c[1] > off]
        else:
            hit = [c for c in chunks if c[0] <= off < c[0] + c[1]]
        possible = [t for t in frames_all if not any(c[2] <= t <= c[3] for c in hit)]
        t0 = time.perf_counter()
        kept, how = _frames_of(p)
        row = {"kind": kind, "offset": off, "kept": len(kept), "possible": len(possible), "how": how,
               "extra": len(set(kept) - set(frames_all)), "s": time.perf_counter() - t0}
        if i % 10 == 0:
            out = subprocess.run([sys.executable, "-m", "mapper.cli", "build", str(p), "--out", str(work / "m.map"),
                                  "--poses", "log", "--max-frames", "20", "--json"], capture_output=True, text=True,
                                 timeout=600)
            err = out.stderr.strip().splitlines()
            row["build_rc"] = out.returncode
            row["build_one_line"] = out.returncode == 0 or len(err) == 1
            shutil.rmtree(work / "m.map", ignore_errors=True)
        rows.append(row)
        p.unlink()
    return rows


def _table(rows: list[dict]) -> list[str]:
    out = ["| damage | copies | frames kept / keepable | copies keeping all keepable | refused (clean) | crashes | "
           "builds run | builds exit 0 | builds one-line |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for kind in ("bit", "zeros", "cut"):
        rs = [r for r in rows if r["kind"] == kind]
        if not rs:
            continue
        builds = [r for r in rs if "build_rc" in r]
        out.append(
            f"| {kind} | {len(rs)} | {sum(r['kept'] for r in rs)} / {sum(r['possible'] for r in rs)} | "
            f"{sum(r['kept'] >= r['possible'] for r in rs)} | {sum(r['how'].startswith('refused') for r in rs)} | "
            f"{sum(r['how'].startswith('CRASH') for r in rs)} | {len(builds)} | "
            f"{sum(r['build_rc'] == 0 for r in builds)} | {sum(r['build_one_line'] for r in builds)} |")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=120)
    ap.add_argument("--n", type=int, default=40, help="damaged copies per split")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    import logging

    from mapper.sim import simulate_log

    logging.getLogger("mapper.ingest").setLevel(logging.ERROR)   # one damage line per copy is not the figure
    with tempfile.TemporaryDirectory(prefix="bench_damaged_logs_") as tmp:
        work = Path(tmp)
        sound = simulate_log("office", work / "office.mcap", frames=args.frames, progress=False)
        frames_all, how = _frames_of(sound)
        assert how == "ok" and len(frames_all) == args.frames, how
        n_chunks = len(_chunks(sound))
        size_mb = sound.stat().st_size / 1e6
        dev = damage(sound, work, n=args.n, seed=18, frames_all=frames_all)
        held = damage(sound, work, n=args.n, seed=1018, frames_all=frames_all)
    crashes = [r for r in dev + held if r["how"].startswith("CRASH")]
    extra = sum(r["extra"] for r in dev + held)
    md = [f"## Damaged logs (`python -m bench.bench_damaged_logs --frames {args.frames} --n {args.n}`)", "",
          f"Machine: {platform.machine()}, {os.cpu_count()} CPUs shared with other work, Python "
          f"{platform.python_version()}. A simulated office log of {args.frames} frames at 160x120 "
          f"({size_mb:.1f} MB in {n_chunks} chunks, as `mapper simulate` writes it), damaged at "
          "seeded random offsets: one flipped bit, 64 zeroed bytes, or cut there. 'Keepable' counts the frames "
          "with no message in a damaged chunk (for a cut: in a chunk the cut reaches), the most any reader can keep. "
          "Every tenth copy is built with `mapper build --poses log --max-frames 20` (annotations segmenter).", "",
          "Development split (seed 18):", "", *_table(dev), "", "Held-back split (seed 1018):", "", *_table(held), "",
          f"Frames yielded that the sound log does not hold: {extra}. Crashes: {len(crashes)}"
          + (f" ({'; '.join(r['how'] for r in crashes[:3])})" if crashes else "") + ".",
          "A flipped bit or zeroed bytes inside a chunk fail its decompression or CRC, so that chunk's frames are lost "
          "(the reader logs its stamps) and every other chunk is kept; a cut keeps every chunk before it. A log "
          "written without chunk CRCs could pass a flipped bit in an image payload unnoticed."]
    text = "\n".join(md)
    print(text)
    if not args.no_write:
        from bench._results import write_section

        write_section("bench_damaged_logs", text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
