#!/usr/bin/env python3
"""`dst bench --json`: the shape of its size sweep and the consistency of its numbers.

    bench_json_test.py DST

Times a tiny sweep (474 disks and two copies of them side by side, one and two
threads, two disk orders, three rounds of 500 steps) and checks, without judging
any speed: every field that other code reads is there (bench/lammps_side_by_side.sh
reads the top-level ns_per_particle_step, dt_factor and polydispersity), each row
has one time per round and reports their median, its ratio to the smallest size
of the same thread count and disk order is taken within each round (so the
smallest size's is exactly 1), ns_per_pair_step is the same time per listed pair,
and `flatness` repeats the largest size's ratios.
"""
import json
import math
import subprocess
import sys
import tempfile

ROUNDS = 3
SIZES = (474, 948)
THREADS = (1, 2)
ORDERS = ("as_prepared", "shuffled")

ROW_FIELDS = {
    # before the round-robin (kept: docs and scripts read them)
    "n", "particles", "threads", "steps", "prepared", "disk_order", "median_contact_index_distance",
    "repeats", "ns_per_particle_step", "ns_per_particle_step_all", "steps_per_strain", "seconds_per_strain",
    "pairs_per_particle", "contacts_per_particle", "list_builds_per_1000_steps",
    # the round-robin's
    "ns_per_pair_step", "smallest_n", "ratio_to_smallest_n", "ratio_to_smallest_n_rounds",
    "ratio_to_smallest_n_round_median", "ratio_to_smallest_n_round_min", "ratio_to_smallest_n_round_max",
}
TOP_FIELDS = {"git_describe", "scene", "dt_factor", "polydispersity", "sizes", "ns_per_particle_step",
              "steps_per_strain", "seconds_per_strain", "rounds", "flatness"}
FLATNESS_FIELDS = {"threads", "disk_order", "ratio", "ratio_min", "ratio_max", "ratio_of_medians", "ratio_rounds"}

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)


def median(values):
    """dst bench's median: the middle value (the upper one of an even count)."""
    return sorted(values)[len(values) // 2]


def close(a, b):
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)


def main():
    dst = sys.argv[1]
    with tempfile.TemporaryDirectory() as work:
        out = subprocess.run([dst, "bench", "--json", "--sizes", ",".join(map(str, SIZES)), "--tile-from",
                              str(SIZES[0]), "--threads", ",".join(map(str, THREADS)), "--disk-order",
                              ",".join(ORDERS), "--repeats", str(ROUNDS), "--seconds", "0.001", "--work-dir",
                              work], check=True, capture_output=True, text=True).stdout
    bench = json.loads(out)
    check(TOP_FIELDS <= bench.keys(), f"top-level fields missing: {TOP_FIELDS - bench.keys()}")
    check(bench["rounds"] == ROUNDS, f"rounds {bench['rounds']}")
    rows = bench["sizes"]
    check(len(rows) == len(SIZES) * len(THREADS) * len(ORDERS), f"{len(rows)} rows")
    by_key = {(r["n"], r["threads"], r["disk_order"]): r for r in rows}
    check(set(by_key) == {(n, t, o) for n in SIZES for t in THREADS for o in ORDERS}, f"rows {sorted(by_key)}")
    for key, row in by_key.items():
        n, threads, order = key
        check(ROW_FIELDS <= row.keys(), f"{key}: fields missing: {ROW_FIELDS - row.keys()}")
        ns = row["ns_per_particle_step_all"]
        check(row["repeats"] == ROUNDS and len(ns) == ROUNDS, f"{key}: {len(ns)} times for {ROUNDS} rounds")
        check(all(t > 0 for t in ns), f"{key}: times {ns}")
        check(row["ns_per_particle_step"] == median(ns), f"{key}: the row's time is not the rounds' median")
        # per listed pair: the same rounds' times over the pairs per particle
        check(math.isclose(row["ns_per_pair_step"], row["ns_per_particle_step"] / row["pairs_per_particle"],
                           rel_tol=1e-9), f"{key}: ns_per_pair_step {row['ns_per_pair_step']}")
        check(row["smallest_n"] == SIZES[0], f"{key}: smallest_n {row['smallest_n']}")
        base = by_key[(SIZES[0], threads, order)]
        ratios = row["ratio_to_smallest_n_rounds"]
        want = [a / b for a, b in zip(ns, base["ns_per_particle_step_all"])]
        check(len(ratios) == ROUNDS and all(close(a, b) for a, b in zip(ratios, want)),
              f"{key}: per-round ratios {ratios}, want {want}")
        check(close(row["ratio_to_smallest_n"], row["ns_per_particle_step"] / base["ns_per_particle_step"]),
              f"{key}: ratio of the medians {row['ratio_to_smallest_n']}")
        check(row["ratio_to_smallest_n_round_median"] == median(ratios), f"{key}: median of the round ratios")
        check(row["ratio_to_smallest_n_round_min"] == min(ratios), f"{key}: min of the round ratios")
        check(row["ratio_to_smallest_n_round_max"] == max(ratios), f"{key}: max of the round ratios")
        if n == SIZES[0]:
            check(ratios == [1.0] * ROUNDS and row["ratio_to_smallest_n"] == 1.0,
                  f"{key}: the smallest size's ratio to itself is not 1: {ratios}")
    flatness = bench["flatness"]
    check(flatness.get("smallest_n") == SIZES[0] and flatness.get("largest_n") == SIZES[-1]
          and flatness.get("rounds") == ROUNDS, f"flatness {flatness}")
    configurations = flatness.get("configurations", [])
    check(len(configurations) == len(THREADS) * len(ORDERS), f"{len(configurations)} flatness configurations")
    for f in configurations:
        check(FLATNESS_FIELDS <= f.keys(), f"flatness fields missing: {FLATNESS_FIELDS - f.keys()}")
        row = by_key[(SIZES[-1], f["threads"], f["disk_order"])]
        check(f["ratio"] == row["ratio_to_smallest_n_round_median"] and f["ratio_min"] ==
              row["ratio_to_smallest_n_round_min"] and f["ratio_max"] == row["ratio_to_smallest_n_round_max"]
              and f["ratio_of_medians"] == row["ratio_to_smallest_n"]
              and f["ratio_rounds"] == row["ratio_to_smallest_n_rounds"], f"flatness {f} against its row")
    # the top-level numbers are the 948-disk, one-thread, as-prepared row's
    top = by_key[(948, 1, "as_prepared")]
    for field in ("ns_per_particle_step", "steps_per_strain", "seconds_per_strain"):
        check(bench[field] == top[field], f"top-level {field} {bench[field]} against the row's {top[field]}")
    for line in failures:
        print("FAIL:", line)
    if failures:
        sys.exit(1)
    print(f"dst bench --json: {len(rows)} rows of {ROUNDS} rounds, their ratios to N = {SIZES[0]} and the flatness "
          "consistent")


if __name__ == "__main__":
    main()
