"""dst export: both formats read back (frames, disks, positions, radii, velocities,
friction flags, box), and bad input exits 2 with a clear message.
    export_test.py DST
"""
import os
import shlex
import subprocess
import sys
import tempfile

import h5py
import numpy as np

DST = sys.argv[1]
N = 40
RUN = f"""\
system: {{n: {N}, lx: 8, seed: 7, excluded_layers: 1}}
friction: {{model: binary, frictional_fraction: 0.5}}
control: {{mode: pressure, J: 1.0e-2}}
run: {{strain: 0.3, settle_time: 0, undrained_settle_time: 0, sample_every: 0.01}}
output: {{snapshot_every: 0.1}}
"""
failures = []


def check(ok, message):
    if not ok:
        failures.append(message)


def read_xyz(text):
    """Frames of an extended XYZ file: (info dict, {property: array})."""
    lines = text.splitlines()
    frames, k = [], 0
    while k < len(lines):
        n = int(lines[k])
        info = dict(item.split("=", 1) for item in shlex.split(lines[k + 1]))
        spec = info["Properties"].split(":")
        rows = [line.split() for line in lines[k + 2:k + 2 + n]]
        props, col = {}, 0
        for name, kind, width in zip(spec[0::3], spec[1::3], spec[2::3]):
            width = int(width)
            cells = [r[col:col + width] for r in rows]
            conv = {"S": str, "R": float, "I": int}[kind]
            arr = np.array([[conv(c) for c in cell] for cell in cells])
            props[name] = arr[:, 0] if width == 1 else arr
            col += width
        check(all(len(r) == col for r in rows), f"xyz frame {len(frames)}: rows do not match Properties")
        frames.append((info, props))
        k += 2 + n
    return frames


def read_lammps(text):
    """Frames of a LAMMPS text dump: (timestep, box bounds, {column: array})."""
    lines = text.splitlines()
    frames, k = [], 0
    while k < len(lines):
        assert lines[k] == "ITEM: TIMESTEP", lines[k]
        step = int(lines[k + 1])
        k += 2
        if lines[k] == "ITEM: TIME":
            k += 2
        assert lines[k] == "ITEM: NUMBER OF ATOMS"
        n = int(lines[k + 1])
        assert lines[k + 2].startswith("ITEM: BOX BOUNDS")
        bounds = [tuple(map(float, lines[k + 3 + d].split())) for d in range(3)]
        header = lines[k + 6].split()
        assert header[:2] == ["ITEM:", "ATOMS"]
        names = header[2:]
        rows = np.array([list(map(float, line.split())) for line in lines[k + 7:k + 7 + n]])
        check(rows.shape == (n, len(names)), f"lammps frame {len(frames)}: {rows.shape} rows for {len(names)} columns")
        frames.append((step, bounds, {name: rows[:, j] for j, name in enumerate(names)}))
        k += 7 + n
    return frames


def dst(*args):
    return subprocess.run([DST, *args], capture_output=True, text=True)


def main():
    with tempfile.TemporaryDirectory() as work:
        with open(os.path.join(work, "run.yaml"), "w") as f:
            f.write(RUN)
        subprocess.run([DST, "run", os.path.join(work, "run.yaml"), "-o", os.path.join(work, "out"), "-q"],
                       check=True, stdout=subprocess.DEVNULL)
        run_h5 = os.path.join(work, "out", "run.h5")
        with h5py.File(run_h5, "r") as f:
            steps = f["particles/all/position/step"][()]
            free_pos = f["particles/all/position/value"][()]
            wall_pos = f["particles/walls/position/value"][()]
            radius = f["checkpoint/radius"][()]
            mu = f["checkpoint/mu"][()]
            vx = f["checkpoint/vx"][()]
            final_step = f["checkpoint"].attrs["step"]
            lx = f["checkpoint"].attrs["lx"]
        frames_expected, disks = len(steps), N + wall_pos.shape[1]
        check(frames_expected == 4, f"{frames_expected} snapshots, expected 4 (strain 0, 0.1, 0.2, 0.3)")
        positions = np.concatenate([free_pos, wall_pos], axis=1)  # free, then walls: the export's order

        xyz_path = os.path.join(work, "frames.xyz")
        r = dst("export", run_h5, "--format", "xyz", "-o", xyz_path)
        check(r.returncode == 0, f"export xyz: exit {r.returncode}: {r.stderr}")
        with open(xyz_path) as f:
            xyz = read_xyz(f.read())
        check(len(xyz) == frames_expected, f"xyz: {len(xyz)} frames, expected {frames_expected}")
        for k, (info, props) in enumerate(xyz):
            check(len(props["pos"]) == disks, f"xyz frame {k}: {len(props['pos'])} disks, expected {disks}")
            check(int(info["Step"]) == steps[k], f"xyz frame {k}: Step {info['Step']}, expected {steps[k]}")
            check(info["pbc"] == "T F F", f"xyz frame {k}: pbc {info['pbc']}")
            check(float(info["Lattice"].split()[0]) == lx, f"xyz frame {k}: box x {info['Lattice']}")
            np.testing.assert_array_equal(props["pos"][:, :2], positions[k])
            np.testing.assert_array_equal(props["radius"], radius)
            np.testing.assert_array_equal(props["frictional"], (mu > 0).astype(int))
            check(("velo" in props) == (steps[k] == final_step), f"xyz frame {k}: velocities where not stored")
        # one position, read as text
        check(xyz[2][1]["pos"][7, 1] == free_pos[2, 7, 1], "xyz: disk 8 of frame 3 is not where run.h5 has it")
        np.testing.assert_array_equal(xyz[-1][1]["velo"][:, 0], vx)
        species = set(xyz[0][1]["species"])
        check(species == {"disk", "bottom_wall", "top_wall"}, f"xyz species {species}")
        check(0 < (xyz[0][1]["frictional"][:N] == 1).sum() < N, "binary 0.5: some disks frictional, some not")

        r = dst("export", run_h5, "--format", "lammps-dump")  # to standard output
        check(r.returncode == 0, f"export lammps-dump: exit {r.returncode}: {r.stderr}")
        dump = read_lammps(r.stdout)
        check(len(dump) == frames_expected, f"lammps: {len(dump)} frames, expected {frames_expected}")
        for k, (step, bounds, cols) in enumerate(dump):
            check(step == steps[k], f"lammps frame {k}: timestep {step}, expected {steps[k]}")
            check(len(cols["id"]) == disks, f"lammps frame {k}: {len(cols['id'])} atoms, expected {disks}")
            check(bounds[0] == (0.0, lx), f"lammps frame {k}: x bounds {bounds[0]}")
            ys = positions[k][:, 1]
            check(bounds[1][0] <= (ys - radius).min(), f"lammps frame {k}: y bounds {bounds[1]} cut the bottom wall")
            check(bounds[1][1] >= (ys + radius).max(), f"lammps frame {k}: y bounds {bounds[1]} cut the top wall")
            np.testing.assert_array_equal(cols["x"], positions[k][:, 0])
            np.testing.assert_array_equal(cols["y"], positions[k][:, 1])
            np.testing.assert_array_equal(cols["type"][N:] > 1, True)
            check(("vx" in cols) == (step == final_step), f"lammps frame {k}: velocities where not stored")
        check(dump[1][2]["x"][12] == free_pos[1, 12, 0], "lammps: disk 13 of frame 2 is not where run.h5 has it")
        np.testing.assert_array_equal(dump[-1][2]["vx"], vx)

        # bad input: exit 2, a message naming the problem
        not_run = os.path.join(work, "other.h5")
        with h5py.File(not_run, "w") as f:
            f.attrs["schema"] = "something.else"
        text_file = os.path.join(work, "run.yaml")
        for args, words in [
            (["export", os.path.join(work, "missing.h5"), "--format", "xyz"], "no such file"),
            (["export", not_run, "--format", "xyz"], "not a dst run file"),
            (["export", text_file, "--format", "xyz"], text_file),
            (["export", run_h5, "--format", "pdb"], "pdb"),
            (["export", run_h5], "--format"),
        ]:
            r = dst(*args)
            check(r.returncode == 2, f"dst {' '.join(args)}: exit {r.returncode}, expected 2")
            check(words in r.stderr, f"dst {' '.join(args)}: stderr does not name {words!r}: {r.stderr!r}")
            check(r.stdout == "", f"dst {' '.join(args)}: wrote to stdout")
    for line in failures:
        print("FAIL:", line)
    if failures:
        sys.exit(1)
    print("dst export: xyz and lammps-dump read back; bad input exits 2")


if __name__ == "__main__":
    main()
