#!/usr/bin/python3
"""Fit a measurement from Python and look at its profile (docs/python.md).

    PYTHONPATH=build/release/python /usr/bin/python3 docs/python_example.py M.json [--plot profile.png]

Fits alpha and sigma_t per band (spec §3.5.2) with appfab.fit_material, evaluates the fitted QD
profile (eq. 3.1) on the measured radii with appfab.qd_profile, prints the table and the colour of the
measured rho (§3.7.1), and with --plot draws measured and fitted profiles with matplotlib when it is
installed (Debian python3-matplotlib); without matplotlib it says so and prints only.
"""
import argparse
import sys

import numpy as np

import appfab


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("measurement", help="an appfab.measurement file (appfab measure, appfab recipe predict, ...)")
    ap.add_argument("--plot", help="write the profiles to this PNG (needs matplotlib)")
    args = ap.parse_args(argv)
    try:
        m = appfab.read_measurement(args.measurement)
        fit = appfab.fit_material(m)
    except appfab.Error as e:  # appfab's message names the file and the field at fault
        print("appfab:", e, file=sys.stderr)
        return 1
    print("%s: eta %.3f, thickness %s mm" % (m.sample, m.eta, m.thickness_mm))
    print("  band    albedo     sigma_t/mm  rho(meas)  rho(fit)   fit range mm")
    curves = []
    for band, b in zip(m.bands, fit.bands):
        tau = b.sigma_t_per_mm * m.thickness_mm
        rho_fit = float(appfab.rho(b.albedo, tau, eta=m.eta))
        print("  %5.1f  %.6f  %.5f     %.5f    %.5f    %.2f..%.2f" % (
            b.centre_nm, b.albedo, b.sigma_t_per_mm, band.rho, rho_fit, b.range_mm[0], b.range_mm[1]))
        r = band.r_mm  # a view of the measurement's samples (no copy)
        model = appfab.qd_profile(b.albedo, b.sigma_t_per_mm, r, eta=m.eta, thickness_mm=m.thickness_mm,
                                  source_radius_mm=0.5 * m.fibre_diameter_mm)
        curves.append((b.centre_nm, r, band.profile, model))
    colour = appfab.Colorimeter(m.band_centres_nm(), "D65", m.eta)
    lab = colour.lab(np.array([b.rho for b in m.bands]))
    print("  colour under D65: L* %.2f a* %.2f b* %.2f" % lab)
    if args.plot:
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib is not installed (Debian: python3-matplotlib): no plot written")
            return 0
        fig, ax = plt.subplots(figsize=(6, 4))
        for centre, r, measured, model in curves:
            line, = ax.semilogy(r, np.clip(measured, 1e-12, None), ".", ms=3, label="%.0f nm measured" % centre)
            ax.semilogy(r, model, "-", color=line.get_color(), label="%.0f nm QD fit" % centre)
        ax.set_xlabel("r (mm)")
        ax.set_ylabel("R(r) (1/mm²)")
        ax.set_title(m.sample)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print("wrote", args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
