"""How fast :func:`skcontact.datasets.read_recording` parses a 10-minute ``all_data.txt``.

Generates a recording of plausible 200 Hz signals (120,000 samples by default), writes it
in the published raw layout, reads it back ``--repeats`` times and reports the median time,
lines/s, MB/s and the file size, plus the peak memory of one more read (tracemalloc). The
result goes to ``benchmarks/results/parse_speed.md``.

Run::

    python benchmarks/bench_parse.py            # 10 minutes of data, 3 timed reads
    python benchmarks/bench_parse.py --samples 12000 --repeats 1 --no-save   # quick look
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np
from common import machine, plausible_recording, versions

from skcontact.datasets import SIGNALS, read_recording, write_recording
from skcontact.datasets.raw import ALL_DATA, BLOCK_LINES

RESULTS = Path(__file__).parent / "results" / "parse_speed.md"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--samples", type=int, default=120_000, help="messages (200 Hz)")
    parser.add_argument("--repeats", type=int, default=3, help="timed reads (median)")
    parser.add_argument("--no-save", action="store_true", help="do not write the results file")
    args = parser.parse_args()

    rec = plausible_recording(args.samples)
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        folder = write_recording(rec, Path(tmp) / "bench")
        write_s = time.perf_counter() - start
        path = folder / ALL_DATA
        size = path.stat().st_size
        n_lines = BLOCK_LINES * args.samples + 1
        times, cpu_times = [], []
        for _ in range(args.repeats):
            start, cpu_start = time.perf_counter(), time.process_time()
            back = read_recording(folder)
            times.append(time.perf_counter() - start)
            cpu_times.append(time.process_time() - cpu_start)
        tracemalloc.start()
        read_recording(folder)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    exact = all(np.array_equal(getattr(back, n), getattr(rec, n)) for n in SIGNALS)
    median = statistics.median(times)
    cpu = statistics.median(cpu_times)
    rows = [
        ("messages (samples)", f"{args.samples:,}"),
        ("lines", f"{n_lines:,}"),
        ("all_data.txt size", f"{size / 1e6:,.1f} MB ({size / args.samples:,.0f} B/message)"),
        ("read_recording, median of " + str(args.repeats), f"{median:.2f} s"),
        ("all read times", ", ".join(f"{x:.2f} s" for x in times)),
        ("lines/s", f"{n_lines / median / 1e6:.2f} M"),
        ("MB/s", f"{size / median / 1e6:.0f}"),
        ("CPU time of a read (median)", f"{cpu:.2f} s = {n_lines / cpu / 1e6:.2f} M lines/s"),
        ("peak traced memory of one read", f"{peak / 1e6:.0f} MB"),
        ("write_recording", f"{write_s:.1f} s"),
        ("signals read back exactly", str(exact)),
        ("1-min load average before / after", f"{load_before:.2f} / {os.getloadavg()[0]:.2f}"),
    ]
    width = max(len(k) for k, _ in rows)
    print("\n".join(f"{k:<{width}}  {v}" for k, v in rows))
    if args.no_save:
        return
    text = [
        "# all_data.txt parse speed",
        "",
        f"`python benchmarks/bench_parse.py --samples {args.samples} --repeats {args.repeats}`"
        f" on {machine()}, {versions('numpy')}.",
        "The unread message fields hold constant full-precision values, so the file has a",
        "realistic size; the read signals are written with `repr` (17 significant digits).",
        "The machine is shared: a load average above its CPU count means other work competed",
        "for the CPUs, which slows the wall-clock figures; the CPU time is less affected.",
        "",
        "| quantity | value |",
        "|---|---|",
        *(f"| {k} | {v} |" for k, v in rows),
        "",
    ]
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text("\n".join(text))
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
