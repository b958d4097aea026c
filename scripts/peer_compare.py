#!/usr/bin/env python3
"""Side by side: flatloft's flattening against libigl's (../shared/peers/flatten_peer.py).

For each mesh: run `flatloft flatten` and the peer's ARAP, evaluate BOTH flattenings with the
peer's metric code (so the numbers are comparable), and check that flatloft's own metrics of its
flattening agree with the peer's metrics of the same flattening.

    scripts/peer_compare.py [--flatloft target/release/flatloft] [--objective l2|minimax] MESH.obj...

Needs the peer's venv (libigl, numpy, scipy); see ../shared/peers/README.md.
"""
import argparse, json, os, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
PEER = os.path.join(HERE, "..", "..", "shared", "peers")
sys.path.insert(0, PEER)
import flatten_peer as fp  # noqa: E402
import numpy as np  # noqa: E402


def read_vt(path):
    V, U, F = [], [], []
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            V.append([float(x) for x in t[1:4]])
        elif t[0] == "vt":
            U.append([float(x) for x in t[1:3]])
        elif t[0] == "f":
            F.append([int(x.split("/")[0]) - 1 for x in t[1:4]])
    return np.array(V), np.array(F), np.array(U)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("meshes", nargs="+")
    ap.add_argument("--flatloft", default=os.path.join(HERE, "..", "target", "release", "flatloft"))
    ap.add_argument("--objective", default="l2")
    a = ap.parse_args()
    rows = []
    for mesh in a.meshes:
        name = os.path.splitext(os.path.basename(mesh))[0]
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            subprocess.run([a.flatloft, "flatten", mesh, "--out", d, "--objective", a.objective], check=True, capture_output=True)
            t_ours = time.perf_counter() - t0
            V, F, U = read_vt(os.path.join(d, name, "flat.obj"))
            ours_report = json.load(open(os.path.join(d, name, "report.json")))["pieces"][0]
        Vp, Fp = fp.read_obj(mesh)
        t0 = time.perf_counter()
        U0, _, _ = fp.run_lscm(Vp, Fp)
        s = fp.best_fit_scale(Vp, Fp, U0)
        Ua, _, info = fp.run_arap(Vp, Fp, U0 * s)
        it = info["iterations"]
        t_peer = time.perf_counter() - t0
        m_ours = fp.distortion(V, F, U)
        m_peer = fp.distortion(Vp, Fp, Ua)
        e_ours, e_peer = fp.arap_energy(V, F, U), fp.arap_energy(Vp, Fp, Ua)
        agree = abs(m_ours["edge_strain"]["max"] - ours_report["strain"]["max_abs"]) <= 1e-6 * max(1.0, m_ours["edge_strain"]["max"]) and \
            abs(m_ours["edge_strain"]["rms"] - ours_report["strain"]["rms"]) <= 1e-6
        rows.append((name, m_ours["edge_strain"]["max"], m_ours["edge_strain"]["rms"], t_ours,
                     m_peer["edge_strain"]["max"], m_peer["edge_strain"]["rms"], t_peer, it, agree, e_ours, e_peer))
    print(f"{'mesh':<28}{'flatloft max':>14}{'rms':>11}{'energy':>12}{'time s':>9}   {'libigl ARAP max':>16}{'rms':>11}{'energy':>12}{'time s':>9}{'iters':>7}  metrics agree")
    for r in rows:
        print(f"{r[0]:<28}{r[1]:>14.5%}{r[2]:>11.5%}{r[9]:>12.4e}{r[3]:>9.3f}   {r[4]:>16.5%}{r[5]:>11.5%}{r[10]:>12.4e}{r[6]:>9.3f}{r[7]:>7}  {r[8]}")
    return 0 if all(r[8] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
