"""The Python bindings (docs/python.md) against the C++ results: each value is compared with what the
`appfab` CLI prints for the same input (its --json output), or with published values.

Environment (set by CTest): PYTHONPATH=<build>/python, APPFAB=<build>/bin/appfab.
"""
import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import appfab

APPFAB = os.environ.get("APPFAB", "appfab")


def cli(*args):
    return subprocess.run([APPFAB, *args], check=True, capture_output=True, text=True).stdout


def cli_json(*args):
    return json.loads(cli(*args, "--json"))


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """Table A.3 pigments, a recipe, and its noise-free predicted measurement (`appfab recipe predict`)."""
    d = tmp_path_factory.mktemp("py")
    cli("bench", "table-a3", "--out", str(d / "P.json"))
    (d / "R.json").write_text(json.dumps({"format": "appfab.recipe", "version": 1, "name": "grey-blue",
                                          "concentrations": {"white": 0.002, "blue": 0.0005},
                                          "thickness_mm": 8}))
    cli("recipe", "predict", "--pigments", str(d / "P.json"), "--recipe", str(d / "R.json"), "--out",
        str(d / "M.json"))
    return d


# ---- errors -------------------------------------------------------------------------------------

def test_errors_are_appfab_error_with_the_message(work):
    with pytest.raises(appfab.Error, match="nope.json"):
        appfab.read_measurement(str(work / "nope.json"))
    (work / "bad.json").write_text('{"format": "appfab.recipe", "version": 1}')
    with pytest.raises(appfab.Error, match="'appfab.recipe' is not 'appfab.measurement'"):
        appfab.read_measurement(str(work / "bad.json"))
    with pytest.raises(appfab.Error, match="albedo"):
        appfab.qd_profile(1.5, 1.0, np.array([1.0]))
    assert issubclass(appfab.Error, RuntimeError)


def test_unknown_keywords_are_named(work):
    m = appfab.read_measurement(str(work / "M.json"))
    with pytest.raises(appfab.Error, match="fit_material: unknown keyword 'max_iteration'"):
        appfab.fit_material(m, max_iteration=3)
    with pytest.raises(appfab.Error, match="lens.design: unknown keyword 'facetz'"):
        appfab.lens.design(np.zeros((8, 8)), np.zeros((8, 8)), facetz=8)
    with pytest.raises(appfab.Error, match="cam.plan: unknown keyword 'stepover'"):
        appfab.cam.plan(heightmap_mm=np.zeros((8, 8)), pixel_mm=0.1, stepover=0.2)
    with pytest.raises(appfab.Error, match="keyword 'facets' = 'eight'"):
        appfab.lens.design(np.zeros((8, 8)), np.zeros((8, 8)), facets="eight")
    with pytest.raises(appfab.Error, match="run_mc: unknown keyword 'photon'"):
        appfab.run_mc(albedo=0.9, photon=10)


# ---- files ----------------------------------------------------------------------------------------

def test_measurement_round_trip_and_views(work):
    m = appfab.read_measurement(str(work / "M.json"))
    on_disk = json.loads((work / "M.json").read_text())
    assert m.sample == on_disk["sample"] and m.eta == on_disk["eta"]
    assert [b.rho for b in m.bands] == [b["rho"] for b in on_disk["bands"]]
    b = m.bands[0]
    r1, r2 = b.r_mm, m.bands[0].r_mm
    assert np.shares_memory(r1, r2) and not r1.flags.owndata  # views of the C++ vector, not copies
    assert np.array_equal(b.profile, on_disk["bands"][0]["profile"]["value"])
    b.profile[0] = 0.125  # writes through the view
    m.sample = "edited"
    appfab.write_measurement(str(work / "M2.json"), m)
    back = appfab.read_measurement(str(work / "M2.json"))
    assert back.bands[0].profile[0] == 0.125 and back.sample == "edited"
    assert back.to_dict()["bands"][1] == m.to_dict()["bands"][1]
    del m  # a view keeps its measurement alive
    assert r1[0] == on_disk["bands"][0]["profile"]["r_mm"][0]


def test_recipe_and_pigments_round_trip(work):
    r = appfab.read_recipe(str(work / "R.json"))
    assert r.concentrations == {"white": 0.002, "blue": 0.0005} and r.thickness_mm == 8
    p = appfab.read_pigments(str(work / "P.json"))
    assert p.to_dict() == appfab.table_a3_pigments().to_dict()
    appfab.write_pigments(str(work / "P2.json"), p)
    assert json.loads((work / "P2.json").read_text())["sigma_s_per_mm"] == p.to_dict()["sigma_s_per_mm"]


# ---- forward models -------------------------------------------------------------------------------

def test_qd_profile_equals_cli(work):
    r = np.array([0.5, 1.0, 2.0, 4.0, 8.0])
    doc = cli_json("optics", "profile", "--albedo", "0.99", "--sigma-t-per-mm", "2", "--thickness-mm", "8",
                   "--r-mm", ",".join(repr(x) for x in r))
    got = appfab.qd_profile(0.99, 2.0, r, eta=1.41, thickness_mm=8.0)
    assert got.shape == r.shape and got.tolist() == pytest.approx(doc["R"], rel=1e-14)
    grid = appfab.qd_profile(0.99, 2.0, r.reshape(5, 1))  # shape kept
    assert grid.shape == (5, 1)


def test_rho_and_its_inverse_equal_cli():
    doc = cli_json("optics", "rho", "--albedo", "0.97", "--optical-thickness", "25", "--eta", "1.45")
    assert appfab.rho(0.97, 25.0, eta=1.45) == pytest.approx(doc["rho"], rel=1e-14)
    albedo = np.array([0.5, 0.9, 0.99, 0.999])
    rho = appfab.rho(albedo, 25.0)
    assert rho.shape == albedo.shape
    assert appfab.albedo_from_rho(rho, 25.0) == pytest.approx(albedo, rel=1e-9)


def test_mc_equals_cli_bit_for_bit():
    doc = cli_json("optics", "mc", "--albedo", "0.9", "--optical-thickness", "5", "--eta", "1.41", "--g", "0.5",
                   "--photons", "40000", "--seed", "3", "--r-bins", "20", "--r-max-mm", "4", "--threads", "1")
    r = appfab.run_mc(albedo=0.9, sigma_t_per_mm=1.0, thickness_mm=5.0, g=0.5, eta=1.41, photons=40000, seed=3,
                      r_bins=20, r_max_mm=4.0, threads=2)  # results do not depend on the thread count
    assert r["diffuse_reflectance"] == doc["diffuse_reflectance"]
    assert r["transmittance"] == doc["transmittance"]
    assert r["R_per_mm2"].tolist() == doc["R_per_mm2"]
    assert not r["R_per_mm2"].flags.owndata  # the C++ result's vector, handed over without a copy


def test_mc_releases_the_gil():
    """A Python thread runs in the middle of a Monte Carlo call (it could not if the GIL were held)."""
    stamps, stop = [], threading.Event()

    def count():
        n = 0
        while not stop.is_set():
            n += 1
            if n % 2000 == 0:
                stamps.append(time.monotonic())

    t = threading.Thread(target=count)
    t.start()
    while not stamps:  # the counter is running
        time.sleep(0.001)
    t0 = time.monotonic()
    appfab.run_mc(albedo=0.9, sigma_t_per_mm=1.0, photons=300000, threads=1, seed=1, r_bins=1)
    t1 = time.monotonic()
    stop.set()
    t.join()
    middle = [s for s in stamps if t0 + 0.25 * (t1 - t0) < s < t1 - 0.25 * (t1 - t0)]
    assert middle, "no Python progress during run_mc (%.2f s)" % (t1 - t0)


# ---- fitters, recipe, dilution ------------------------------------------------------------------

def test_fit_material_equals_cli(work):
    doc = cli_json("fit", "material", "--measurement", str(work / "M.json"))
    f = appfab.fit_material(appfab.read_measurement(str(work / "M.json")))
    assert len(f.bands) == len(doc["bands"])
    for b, d in zip(f.bands, doc["bands"]):
        assert b.albedo == pytest.approx(d["albedo"], rel=1e-12)
        assert b.sigma_t_per_mm == pytest.approx(d["sigma_t_per_mm"], rel=1e-12)
        assert b.residual.total == pytest.approx(d["residual"]["total"], rel=1e-9, abs=1e-15)


def test_fit_pigments_equals_cli(work):
    """A small database (white, yellow and blue dilution sets) of predicted measurements."""
    p = appfab.read_pigments(str(work / "P.json"))
    sets = {"white": [{"white": 0.0005}, {"white": 0.002}, {"white": 0.004}],
            "yellow": [{"white": 0.0005, "yellow": 0.0002}, {"white": 0.0005, "yellow": 0.0018}],
            "blue": [{"white": 0.0005, "blue": 4.5e-6}, {"white": 0.0005, "blue": 4.1e-5}]}
    db = appfab.Database()
    db.components = ["white", "yellow", "blue", "base"]
    samples = appfab.SampleList()
    for name, recipes in sets.items():
        for i, c in enumerate(recipes):
            rp = work / ("db_%s_%d.json" % (name, i))
            rp.write_text(json.dumps({"format": "appfab.recipe", "version": 1, "name": "%s-%d" % (name, i),
                                      "concentrations": c, "thickness_mm": 30}))
            mp = work / ("db_%s_%d_m.json" % (name, i))
            cli("recipe", "predict", "--pigments", str(work / "P.json"), "--recipe", str(rp), "--out", str(mp))
            s = appfab.DatabaseSample()
            s.name, s.dilution_set, s.concentrations = "%s-%d" % (name, i), name, c
            s.measurement = appfab.read_measurement(str(mp))
            samples.append(s)
    db.samples = samples
    appfab.write_database(str(work / "db.json"), db)
    assert appfab.read_database(str(work / "db.json")).concentration_matrix().shape == (7, 4)
    cli("fit", "pigments", "--database", str(work / "db.json"), "--out", str(work / "fitted.json"))
    want = appfab.read_pigments(str(work / "fitted.json"))
    got = appfab.fit_pigments(appfab.read_database(str(work / "db.json")))
    assert got.components == want.components
    assert np.allclose(got.sigma_s_per_mm, want.sigma_s_per_mm, rtol=1e-9, atol=0)
    assert np.allclose(got.sigma_a_per_mm, want.sigma_a_per_mm, rtol=1e-9, atol=1e-15)
    # ... and they are the pigments the measurements were predicted from (noise-free data).
    white = p.components.index("white")
    assert got.sigma_s_per_mm[0] == pytest.approx(p.sigma_s_per_mm[white], rel=1e-3)


def test_recipe_and_dilution_equal_cli(work):
    doc = cli_json("recipe", "--pigments", str(work / "P.json"), "--target", str(work / "M.json"))
    r = appfab.recipe(appfab.read_pigments(str(work / "P.json")), appfab.read_measurement(str(work / "M.json")))
    assert r.concentrations.keys() == doc["concentrations"].keys()
    for k, v in doc["concentrations"].items():
        assert r.concentrations[k] == pytest.approx(v, rel=1e-9, abs=1e-12)
    assert r.concentrations["blue"] == pytest.approx(0.0005, rel=1e-6)  # the mix it was predicted from
    appfab.write_recipe(str(work / "R_py.json"), r)
    plan_cli = cli_json("dilution", "--recipes", str(work / "R_py.json"), "--sample-g", "200")
    plan = appfab.dilution_plan([appfab.read_recipe(str(work / "R_py.json"))], sample_g=200.0)
    assert plan["steps"] == plan_cli["steps"] and plan["master_use_g"] == plan_cli["master_use_g"]
    assert "base" in plan["text"]
    with pytest.raises(appfab.Error, match="sample_g"):
        appfab.dilution_plan([r], sample_g=-1.0)


# ---- colour -------------------------------------------------------------------------------------

def test_colour_equals_cli_and_published_values(work):
    doc = cli_json("color", "measurement", str(work / "M.json"), "--illuminant", "D65")
    m = appfab.read_measurement(str(work / "M.json"))
    c = appfab.Colorimeter(m.band_centres_nm(), "D65", m.eta)
    lab = c.lab([b.rho for b in m.bands])
    assert lab == pytest.approx((doc["lab"]["L"], doc["lab"]["a"], doc["lab"]["b"]), rel=1e-12)
    assert c.spectrum([b.rho for b in m.bands]).tolist() == pytest.approx(doc["reconstruction"]["reflectance"],
                                                                           rel=1e-12)
    # Sharma, Wu & Dalal (2005), Table 1, pairs 1 and 17.
    assert appfab.ciede2000((50, 2.6772, -79.7751), (50, 0, -82.7485)) == pytest.approx(2.0425, abs=5e-5)
    assert appfab.ciede2000((50, 2.5, 0), (73, 25, -18)) == pytest.approx(27.1492, abs=5e-5)
    # The white of D65 maps to L* = 100 and to sRGB white.
    white = appfab.white_point("D65")
    assert appfab.xyz_to_lab(white, white) == pytest.approx((100, 0, 0), abs=1e-12)
    assert appfab.xyz_to_srgb(white, white)["encoded"] == pytest.approx((1, 1, 1), abs=1e-4)
    assert appfab.srgb_decode(appfab.srgb_encode(np.array([0.001, 0.5]))) == pytest.approx([0.001, 0.5])


# ---- lens and cam -------------------------------------------------------------------------------

def test_lens_design_and_cam_plan_equal_cli(work):
    cli("lens", "example", "--size", "64", "--out", str(work / "ex"))
    src, tgt = str(work / "ex" / "circles.png"), str(work / "ex" / "panda.png")
    opts = ["--facets", "8", "--microfacets", "3", "--lens-mm", "20", "--base-mm", "2", "--max-thickness-mm", "6"]
    report = cli_json("lens", "design", "--source", src, "--target", tgt, *opts, "--out", str(work / "lens"))
    d = appfab.lens.design(appfab.read_gray_png(src), appfab.read_gray_png(tgt), facets=8, microfacets=3,
                           lens_mm=20.0, base_thickness_mm=2.0, max_thickness_mm=6.0)
    assert d["psnr_db"] == pytest.approx(report["psnr_db"], rel=1e-12)
    assert d["ssim"] == pytest.approx(report["ssim"], rel=1e-12)
    assert d["thickness_mm_max"] == pytest.approx(report["thickness_mm_max"], rel=1e-12)
    assert d["heightmap_mm"].ndim == 2 and d["view"].dtype == np.float32
    plan_opts = dict(stock_mm=(30, 30, 7), stepover_mm=1.0)
    summary = cli_json("cam", "plan", "--lens", str(work / "lens" / "lens.json"), "--stock-mm", "30,30,7",
                       "--stepover-mm", "1.0", "--out", str(work / "cli.rml"))
    got = appfab.cam.plan(lens=str(work / "lens" / "lens.json"), out=str(work / "py.rml"), **plan_opts)
    assert got["toolpoints"] == summary["toolpoints"]
    assert got["estimated_minutes"] == pytest.approx(summary["estimated_minutes"], rel=1e-12)
    assert (work / "py.rml").read_bytes() == (work / "cli.rml").read_bytes()


# ---- the example script -------------------------------------------------------------------------

def test_docs_example_runs(work):
    example = os.path.join(os.path.dirname(__file__), "..", "..", "..", "docs", "python_example.py")
    out = subprocess.run([sys.executable, example, str(work / "M.json")], check=True, capture_output=True,
                         text=True).stdout
    fit = cli_json("fit", "material", "--measurement", str(work / "M.json"))
    for b in fit["bands"]:
        assert "%.6f" % b["albedo"] in out
    assert "colour under D65" in out
