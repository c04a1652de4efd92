#!/usr/bin/python3
"""Compare a run of cases/validation/mueller.cfg with the void fraction Mueller et al. (2008)
measured by MRI (../shared/validation/mueller2008): the gas volume fraction of the gas
snapshots, averaged over the depth (z) and over the snapshots in a time window, at the
measured heights (linear between cell rows) and the measured x (linear between cell
centres).  Prints per height the RMS (with its standard error from a delete-one-block jackknife
over the same blocks) and mean difference, the values next to either wall,
the peak and its position, the mean over the width, and the standard error of the
simulated time mean from block averages (10 consecutive blocks of snapshots); writes
profiles.csv and summary.json.  Exit 1 when a criterion of issue 25 fails (RMS at most
0.04 at 16.4 mm and 0.05 at 31.2 mm).

With --average the time mean is the run's own average.h5 (the exact time integral over
every step of its window time.average_from..time.end, docs/snapshots.md "Time averages")
instead of the snapshots' mean; its window is the file's (--window, when given, must be
it), and the standard error needs the snapshots: it is taken from the blocks of the gas
snapshots in that window when there are at least 2, else left out (null).

With --particles B (and --window) the void fraction comes from the particle snapshots
alone, without the gas grid or its void-fraction kernel: one minus the solid volume of the
spheres (each sampled by a fixed set of points spread uniformly over its volume) within
x bins of width B mm over the whole depth and a slab of B mm around each height, the
frame-weighted time mean over the snapshots (what the MRI's time-averaged signal
measures).  This separates the distribution of the particles from the grid and kernel
that map it to the gas cells (issue 25: "the averaging").

usage: mueller_compare.py RUNDIR DATADIR (--window T0:T1 | --average [--window T0:T1])
                          [--particles B] [-o OUTDIR]
"""
import argparse, glob, json, math, os, re, sys
import h5py
import numpy as np

CRIT = {16.4: 0.04, 31.2: 0.05}
NAMES = ("void_fraction", "alpha_g")  # the snapshot's name for alpha_g (older runs: alpha_g)


def grid_of(run, h5):
    """origin (x, y, z) and cell size from the snapshot's attributes or its XDMF."""
    a = h5.attrs
    if "grid_origin" in a and "grid_cell_size" in a:
        return np.array(a["grid_origin"], float), float(np.ravel(a["grid_cell_size"])[0])
    xmf = open(os.path.join(run, "gas.xmf")).read()
    items = re.findall(r'<DataItem Dimensions="3"[^>]*Format="XML">([^<]*)</DataItem>', xmf)
    return np.array(items[0].split(), float), float(items[1].split()[0])


def load(run, t0, t1):
    files = sorted(glob.glob(os.path.join(run, "gas_[0-9]*.h5")))
    snaps = []
    for f in files:
        with h5py.File(f, "r") as h:
            t = float(np.ravel(h.attrs["time"])[0])
            if t < t0 - 1e-9 or t > t1 + 1e-9:
                continue
            name = next(n for n in NAMES if n in h)
            a = np.array(h[name], float)  # (z, y, x)
            fluid = np.isfinite(a)  # the snapshots blank every cell that is not gas (NaN)
            origin, hcell = grid_of(run, h)
            snaps.append((t, a, fluid))
    if not snaps:
        sys.exit(f"mueller_compare: no gas snapshot of {run} lies in {t0}:{t1} s")
    return snaps, origin, hcell


def load_average(run):
    """the void fraction of RUNDIR/average.h5 and its window (s)."""
    path = os.path.join(run, "average.h5")
    if not os.path.exists(path):
        sys.exit(f"mueller_compare: no {path} (a run of an older spraybed? use --window alone)")
    with h5py.File(path, "r") as h:
        a = np.array(h["void_fraction"], float)
        w = (float(np.ravel(h.attrs["average_from"])[0]), float(np.ravel(h.attrs["average_to"])[0]))
        origin, hcell = grid_of(run, h)
    return a, np.isfinite(a), origin, hcell, w


def sphere_points(n=400, seed=7):
    """n points spread uniformly over the unit ball (fixed: the same for every run)."""
    g = np.random.default_rng(seed)
    v = g.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    return v * g.random(n)[:, None] ** (1 / 3)


def particle_profiles(run, t0, t1, heights, b, lx=0.044, lz=0.010):
    """void fraction across x (bins of width b, whole depth) in slabs of thickness b at each
    height (mm), from the particle snapshots in [t0, t1]: one array per snapshot and height."""
    files = sorted(glob.glob(os.path.join(run, "particles_[0-9]*.h5")))
    unit = sphere_points()
    nb = int(round(lx / b))
    out = {y: [] for y in heights}
    for f in files:
        with h5py.File(f, "r") as h:
            t = float(np.ravel(h.attrs["time"])[0])
            if t < t0 - 1e-9 or t > t1 + 1e-9:
                continue
            x = np.array(h["position"], float)
            r = 0.5 * np.array(h["diameter"], float)
        for ymm in heights:
            y = ymm * 1e-3
            near = np.abs(x[:, 1] - y) < r + 0.5 * b
            pts = x[near][:, None, :] + r[near][:, None, None] * unit[None, :, :]
            vol = (4 / 3 * math.pi * r[near] ** 3 / len(unit))[:, None] * np.ones(len(unit))
            inside = np.abs(pts[..., 1] - y) < 0.5 * b
            k = np.floor((pts[..., 0] + 0.5 * lx) / b).astype(int)
            ok = inside & (k >= 0) & (k < nb)
            solid = np.bincount(k[ok], weights=vol[ok], minlength=nb)
            out[ymm].append(1 - solid / (b * lz * b))
    if not out[heights[0]]:
        sys.exit(f"mueller_compare: no particle snapshot of {run} lies in {t0}:{t1} s")
    xc = (np.arange(nb) + 0.5) * b  # from the left wall
    return xc, {y: np.array(v) for y, v in out.items()}


def profile(a, fluid, origin, h, y):
    """depth-averaged alpha along x at height y (linear between the rows' centres)."""
    j = (y - origin[1]) / h - 0.5
    j0 = int(math.floor(j)); w = j - j0
    rows = []
    for jj in (j0, j0 + 1):
        f = fluid[:, jj, :]
        s = np.where(f, a[:, jj, :], 0).sum(axis=0)
        n = f.sum(axis=0)
        rows.append(np.where(n > 0, s / np.maximum(n, 1), np.nan))
    return (1 - w) * rows[0] + w * rows[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run"); ap.add_argument("data")
    ap.add_argument("--window", default=None); ap.add_argument("-o", default=None)
    ap.add_argument("--average", action="store_true",
                    help="the time mean from the run's average.h5 instead of the snapshots")
    ap.add_argument("--particles", type=float, default=None, metavar="B",
                    help="the void fraction from the particle snapshots, bins and slabs of B mm")
    o = ap.parse_args()
    if not o.window and not o.average:
        ap.error("give --window T0:T1 (the snapshots' mean) or --average (average.h5)")
    if o.particles is not None and (o.average or not o.window or o.particles <= 0):
        ap.error("--particles B needs --window T0:T1 (not --average) and B > 0")
    avg = None
    part = None
    if o.particles is not None:
        t0, t1 = (float(v) for v in o.window.split(":"))
        part = particle_profiles(o.run, t0, t1, (16.4, 31.2), o.particles * 1e-3)
        snaps = [None] * len(part[1][16.4])
    elif o.average:
        avg = load_average(o.run)
        t0, t1 = avg[4]
        if o.window:
            w0, w1 = (float(v) for v in o.window.split(":"))
            if abs(w0 - t0) > 1e-9 or abs(w1 - t1) > 1e-9:
                sys.exit(f"mueller_compare: --window {o.window} is not average.h5's window {t0}:{t1} s")
        try:  # the snapshots of the window (t0, t1], for the standard error only
            snaps = load(o.run, t0 + 2e-9, t1)[0]
        except SystemExit:
            snaps = []
        origin, h = avg[2], avg[3]
    else:
        t0, t1 = (float(v) for v in o.window.split(":"))
        snaps, origin, h = load(o.run, t0, t1)
    out = o.o or o.run
    wall = -0.022  # the bed's left wall (44 mm box centred on x = 0)
    if part is None:
        nx = (avg[0] if avg else snaps[0][1]).shape[2]
        xc = origin[0] + (np.arange(nx) + 0.5) * h
    else:
        xc = part[0] + wall
    kind = "average.h5" if avg else "snapshots"
    if part is not None:
        kind = f"particle snapshots, {o.particles:g} mm bins and slabs"
    summary = {"run": o.run, "window_s": [t0, t1], "snapshots": len(snaps),
               "time_mean": kind, "heights": {}}
    rows = []
    ok = True
    for ymm, fname in ((16.4, "U0.6_y16.4mm.csv"), (31.2, "U0.6_y31.2mm.csv")):
        d = np.loadtxt(os.path.join(o.data, fname), delimiter=",", skiprows=1)
        xd, ed = d[:, 0], d[:, 1]
        if part is not None:
            per = part[1][ymm]
        else:
            per = np.array([profile(a, f, origin, h, ymm * 1e-3) for _, a, f in snaps]) if snaps else None
        if avg:
            pa = profile(avg[0], avg[1], origin, h, ymm * 1e-3)
            good = np.isfinite(pa)
            if per is not None: good &= np.all(np.isfinite(per), axis=0)
            mean = pa[good]
        else:
            good = np.all(np.isfinite(per), axis=0)
        xs = xc[good] - wall
        ps = per[:, good] if per is not None else None
        if not avg:
            mean = ps.mean(axis=0)
        nb = min(10, len(snaps))
        parts = np.array_split(ps, nb) if nb > 1 else []
        if nb > 1:
            blocks = np.array([b.mean(axis=0) for b in parts])
            se = blocks.std(axis=0, ddof=1) / math.sqrt(nb)
        else:
            se = np.full_like(mean, np.nan)
        sim = np.interp(xd, xs, mean)
        sim_se = np.interp(xd, xs, se)
        diff = sim - ed
        rms = float(np.sqrt(np.mean(diff ** 2)))
        # the RMS's own standard error: delete-one-block jackknife over the same blocks (the
        # time mean without block b, shifted by the time mean's offset of an average.h5)
        rms_se = None
        if nb > 2:
            off = mean - ps.mean(axis=0)
            rj = []
            for b in range(nb):
                keep = np.concatenate([c for k, c in enumerate(parts) if k != b])
                dj = np.interp(xd, xs, keep.mean(axis=0) + off) - ed
                rj.append(math.sqrt(float(np.mean(dj ** 2))))
            rj = np.array(rj)
            rms_se = float(math.sqrt((nb - 1) / nb * np.sum((rj - rj.mean()) ** 2)))
        k = int(np.argmax(sim)); kd = int(np.argmax(ed))
        r = {
            "rms": rms, "rms_se": rms_se, "mean_difference": float(diff.mean()),
            "wall_left": [float(sim[:2].mean()), float(ed[:2].mean())],
            "wall_right": [float(sim[-2:].mean()), float(ed[-2:].mean())],
            "peak": [float(sim[k]), float(ed[kd])], "peak_x_m": [float(xd[k]), float(xd[kd])],
            "width_mean": [float(sim.mean()), float(ed.mean())],
            "se_of_time_mean": float(np.mean(sim_se)) if nb > 1 else None, "criterion_rms": CRIT[ymm],
            "pass": rms <= CRIT[ymm],
        }
        ok &= r["pass"]
        summary["heights"][f"{ymm} mm"] = r
        for xi, s, e, m in zip(xd, sim, sim_se, ed):
            rows.append((ymm, xi, s, e, m))
        src = f"average.h5, {len(snaps)} snapshots for the SE" if avg else f"{len(snaps)} snapshots"
        if part is not None:
            src = f"{len(snaps)} particle snapshots, {o.particles:g} mm bins"
        rse = f" +- {rms_se:.4f}" if rms_se is not None else ""
        print(f"y = {ymm} mm ({src}, {t0}-{t1} s): RMS {rms:.4f}{rse} "
              f"(criterion {CRIT[ymm]}), mean difference {diff.mean():+.4f}; "
              f"walls {r['wall_left'][0]:.3f}/{r['wall_right'][0]:.3f} against "
              f"{r['wall_left'][1]:.3f}/{r['wall_right'][1]:.3f}; peak {sim[k]:.3f} at "
              f"{xd[k]*1e3:.1f} mm against {ed[kd]:.3f} at {xd[kd]*1e3:.1f} mm; width mean "
              f"{sim.mean():.3f} against {ed.mean():.3f}; SE of the time mean {np.mean(sim_se):.4f}"
              f" -> {'PASS' if r['pass'] else 'FAIL'}")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "profiles.csv"), "w") as f:
        f.write("y [mm],x [m from the left wall],void_fraction_sim [-],se_sim [-],void_fraction_mri [-]\n")
        for r in rows:
            f.write("%.1f,%.6g,%.6f,%.6f,%.6f\n" % r)
    json.dump(summary, open(os.path.join(out, "summary.json"), "w"), indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
