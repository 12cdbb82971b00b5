"""`appfab export mitsuba3|pbrt-v4` (docs/export.md), checked without either renderer:

* schema: the Mitsuba 3 XML parsed with a real XML parser (xml.etree), the pbrt-v4 file with a small
  tokenizer of its grammar (quoted strings, [ ] lists, numbers, directives); the values found there
  against the material the CLI fitted to the measurement (`appfab fit material --json`) and its eta,
  thickness and units;
* transport: the medium read back from the written file (not from memory) and the same slab traced by
  the project's own Monte Carlo engine (`appfab optics mc --source inside`), whose reflectance rho
  (eq. 3.2: the escaping scattered light / (1 - 2 C1(1/eta))) must equal the measurement's rho within
  4 standard errors of the Monte Carlo (plus the rho table's 3e-5, rho_table.h).

The measurement is `appfab recipe predict` of a known mix (rho from the table, profile from QD), so
the fit recovers the mix and the check is of the exported medium, not of the fitter.
Environment: APPFAB (the appfab executable).
"""
import json
import os
import re
import subprocess
import xml.etree.ElementTree as ET

import pytest

APPFAB = os.environ.get("APPFAB", "appfab")
PHOTONS = 200000


def run(*args):
    out = subprocess.run([APPFAB, *args], check=True, capture_output=True, text=True).stdout
    return out


def run_json(*args):
    return json.loads(run(*args, "--json"))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("export")
    p, r, m = d / "P.json", d / "R.json", d / "M.json"
    run("bench", "table-a3", "--out", str(p))
    r.write_text(json.dumps({"format": "appfab.recipe", "version": 1, "name": "grey-blue",
                             "concentrations": {"white": 0.002, "blue": 0.0005}, "thickness_mm": 8}))
    run("recipe", "predict", "--pigments", str(p), "--recipe", str(r), "--out", str(m))
    return {"dir": d, "pigments": p, "recipe": r, "measurement": m,
            "m": json.loads(m.read_text()), "fit": run_json("fit", "material", "--measurement", str(m))}


def parse_spectrum(text):
    """Mitsuba 3 '<lambda>:<value>, ...' -> ([lambda], [value])."""
    pairs = [item.split(":") for item in text.split(",")]
    return [float(a) for a, _ in pairs], [float(b) for _, b in pairs]


def mitsuba_medium(path):
    """Read the exported scene: per band (albedo, sigma_t per mm), eta, thickness in mm."""
    root = ET.parse(path).getroot()
    assert root.tag == "scene" and root.get("version") == "3.0.0"
    unit_mm = float(re.search(r"1 scene unit = ([0-9.e+-]+) mm", open(path).read()).group(1))
    medium = root.find("medium")
    assert medium.get("type") == "homogeneous" and medium.get("id") == "sample"
    wl, albedo = parse_spectrum(medium.find("spectrum[@name='albedo']").get("value"))
    wl2, st = parse_spectrum(medium.find("spectrum[@name='sigma_t']").get("value"))
    assert wl == wl2
    scale = float(medium.find("float[@name='scale']").get("value"))
    assert max(st) == 1.0  # normalised (Mitsuba 3 rejects RGB components above 1)
    assert medium.find("boolean[@name='sample_emitters']").get("value") == "false"
    assert medium.find("phase").get("type") == "hg"
    shape = root.find("shape")
    assert shape.get("type") == "cube"
    assert shape.find("ref").get("name") == "interior" and shape.find("ref").get("id") == "sample"
    bsdf = shape.find("bsdf")
    assert bsdf.get("type") == "dielectric"
    eta = float(bsdf.find("float[@name='int_ior']").get("value"))
    assert float(bsdf.find("float[@name='ext_ior']").get("value")) == 1.0
    half_z = float(shape.find("transform/scale").get("z"))
    assert float(shape.find("transform/translate").get("z")) == -half_z  # top face at z = 0
    assert root.find("integrator").get("type") == "volpath"
    assert root.find("emitter").get("type") == "directional"
    # The end bands' values are repeated at 360 and 830 nm (docs/export.md).
    assert wl[0] == 360 and wl[-1] == 830 and albedo[0] == albedo[1] and st[-1] == st[-2]
    bands = [(wl[i], albedo[i], st[i] * scale / unit_mm) for i in range(1, len(wl) - 1)]
    return bands, eta, 2 * half_z * unit_mm


def pbrt_tokens(text):
    """pbrt-v4 scene tokens: directives, quoted strings, '[', ']', numbers; comments dropped."""
    tokens = []
    for m in re.finditer(r'#[^\n]*|"((?:[^"\\]|\\.)*)"|(\[|\])|([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)|([A-Za-z]+)|(\S)', text):
        if m.group(0).startswith("#"):
            continue
        if m.group(5):
            raise AssertionError("unexpected character %r" % m.group(5))
        if m.group(1) is not None:
            tokens.append(("str", m.group(1)))
        elif m.group(2):
            tokens.append((m.group(2), m.group(2)))
        elif m.group(3):
            tokens.append(("num", float(m.group(3))))
        else:
            tokens.append(("word", m.group(4)))
    return tokens


def pbrt_statements(text):
    """[(directive, [positional strings], {"type name": [values]})]."""
    out, tokens, i = [], pbrt_tokens(text), 0
    while i < len(tokens):
        kind, word = tokens[i]
        assert kind == "word", "a statement starts with a directive, got %r" % (word,)
        i += 1
        positional, params = [], {}
        while i < len(tokens) and tokens[i][0] != "word":
            if tokens[i][0] == "num":
                positional.append(tokens[i][1])
                i += 1
                continue
            assert tokens[i][0] == "str"
            name = tokens[i][1]
            i += 1
            if len(name.split()) == 2 and i < len(tokens) and tokens[i][0] == "[":
                i += 1
                values = []
                while tokens[i][0] != "]":
                    values.append(tokens[i][1])
                    i += 1
                i += 1
                params[name] = values
            else:
                positional.append(name)
        out.append((word, positional, params))
    return out


def pbrt_medium(path):
    stmts = pbrt_statements(open(path).read())
    unit_mm = float(re.search(r"1 scene unit = ([0-9.e+-]+) mm", open(path).read()).group(1))
    names = [s[0] for s in stmts]
    for needed in ("LookAt", "Camera", "Integrator", "Film", "WorldBegin", "LightSource", "MakeNamedMedium",
                   "AttributeBegin", "Material", "MediumInterface", "Shape", "AttributeEnd"):
        assert needed in names, needed
    assert names.index("WorldBegin") < names.index("MakeNamedMedium")
    med = next(s for s in stmts if s[0] == "MakeNamedMedium")
    assert med[1] == ["sample"] and med[2]["string type"] == ["homogeneous"]
    assert med[2]["float scale"] == [1.0] and med[2]["float g"] == [0.0]
    sa, ss = med[2]["spectrum sigma_a"], med[2]["spectrum sigma_s"]
    mat = next(s for s in stmts if s[0] == "Material")
    assert mat[1] == ["dielectric"]
    assert next(s for s in stmts if s[0] == "MediumInterface")[1] == ["sample", ""]
    shape = next(s for s in stmts if s[0] == "Shape")
    assert shape[1] == ["trianglemesh"]
    z = shape[2]["point3 P"][2::3]
    assert len(shape[2]["integer indices"]) == 36
    assert sa[0] == 360 and sa[-2] == 830 and sa[1] == sa[3] and ss[-1] == ss[-3]
    bands = []
    for i in range(2, len(sa) - 2, 2):
        assert sa[i] == ss[i]
        st = (sa[i + 1] + ss[i + 1]) / unit_mm
        bands.append((sa[i], ss[i + 1] / (sa[i + 1] + ss[i + 1]), st))
    return bands, mat[2]["float eta"][0], (max(z) - min(z)) * unit_mm


def check_against_fit(bands, eta, thickness_mm, files):
    m, fit = files["m"], files["fit"]
    assert eta == pytest.approx(m["eta"], rel=1e-15)
    assert thickness_mm == pytest.approx(m["thickness_mm"], rel=1e-12)
    assert len(bands) == len(fit["bands"])
    for (wl, albedo, st), fb in zip(bands, fit["bands"]):
        assert wl == fb["centre_nm"]
        assert albedo == pytest.approx(fb["albedo"], rel=1e-12)
        assert st == pytest.approx(fb["sigma_t_per_mm"], rel=1e-12)


def check_transport(bands, eta, thickness_mm, files):
    """Our own MC on the medium read back from the file vs the measurement's rho."""
    for (wl, albedo, st), mb in zip(bands, files["m"]["bands"]):
        tau = st * thickness_mm
        mc = run_json("optics", "mc", "--albedo", repr(albedo), "--optical-thickness", repr(tau), "--eta",
                      repr(eta), "--source", "inside", "--photons", str(PHOTONS), "--r-bins", "0", "--seed", "7")
        table = run_json("optics", "rho", "--albedo", repr(albedo), "--optical-thickness", repr(tau), "--eta",
                         repr(eta))
        norm = table["escape_reflectance"] / table["rho"]  # 1 - 2 C1(1/eta)
        rho_mc = (mc["diffuse_reflectance"] - mc["unscattered_reflectance"]) / norm
        err = mc["diffuse_reflectance_stderr"] / norm
        print("%g nm: rho_MC %.5f +- %.5f, measurement %.5f" % (wl, rho_mc, err, mb["rho"]))
        assert abs(rho_mc - mb["rho"]) < 4 * err + 3e-5, (wl, rho_mc, err, mb["rho"])


def test_mitsuba3_schema_and_transport(files):
    out = files["dir"] / "scene.xml"
    doc = run_json("export", "mitsuba3", "--measurement", str(files["measurement"]), "--out", str(out))
    assert doc["renderer"] == "mitsuba3"
    bands, eta, d = mitsuba_medium(out)
    check_against_fit(bands, eta, d, files)
    check_transport(bands, eta, d, files)


def test_pbrt_v4_schema_and_transport(files):
    out = files["dir"] / "scene.pbrt"
    run("export", "pbrt-v4", "--measurement", str(files["measurement"]), "--out", str(out))
    bands, eta, d = pbrt_medium(out)
    check_against_fit(bands, eta, d, files)
    check_transport(bands, eta, d, files)


def test_scene_units_scale_the_coefficients(files):
    """1 scene unit = 1 m: lengths / 1000, coefficients per unit * 1000; the medium read back is the same."""
    out = files["dir"] / "metres.xml"
    run("export", "mitsuba3", "--measurement", str(files["measurement"]), "--scene-unit-mm", "1000", "--out",
        str(out))
    bands, eta, d = mitsuba_medium(out)
    check_against_fit(bands, eta, d, files)
    root = ET.parse(out).getroot()
    assert float(root.find("shape/transform/scale").get("x")) == pytest.approx(0.05)  # 100 mm slab


def test_recipe_rgb_and_beam(files):
    """A recipe's mix as RGB at 610/550/465 nm; the beam light is a spot at normal incidence."""
    out = files["dir"] / "rgb.xml"
    run("export", "mitsuba3", "--recipe", str(files["recipe"]), "--pigments", str(files["pigments"]), "--colour",
        "rgb", "--lighting", "beam", "--out", str(out))
    root = ET.parse(out).getroot()
    rgb = [float(v) for v in root.find("medium/rgb[@name='sigma_t']").get("value").split(",")]
    assert len(rgb) == 3 and max(rgb) == 1.0
    albedo = [float(v) for v in root.find("medium/rgb[@name='albedo']").get("value").split(",")]
    # The blue channel (465 nm) is the 465 nm band itself.
    fb = files["fit"]["bands"][0]
    assert fb["centre_nm"] == 465.0 and albedo[2] == pytest.approx(fb["albedo"], rel=1e-9)
    emitter = root.find("emitter")
    assert emitter.get("type") == "spot"


def test_errors_name_the_option(files):
    bad = subprocess.run([APPFAB, "export", "mitsuba3", "--measurement", str(files["measurement"]), "--colour",
                          "cmyk", "--out", str(files["dir"] / "x.xml")], capture_output=True, text=True)
    assert bad.returncode == 1 and "colour = 'cmyk'" in bad.stderr
    both = subprocess.run([APPFAB, "export", "pbrt-v4", "--measurement", str(files["measurement"]), "--recipe",
                           str(files["recipe"]), "--out", str(files["dir"] / "x.pbrt")], capture_output=True,
                          text=True)
    assert both.returncode == 2
    (files["dir"] / "bad.stl").write_text("solid nothing\nendsolid\n")
    stl = subprocess.run([APPFAB, "export", "mitsuba3", "--measurement", str(files["measurement"]), "--mesh",
                          str(files["dir"] / "bad.stl"), "--out", str(files["dir"] / "x.xml")], capture_output=True,
                         text=True)
    assert stl.returncode == 1 and "bad.stl" in stl.stderr
    assert not (files["dir"] / "x.xml").exists() and not (files["dir"] / "x.xml.ply").exists()


def test_mesh_from_a_lens_design(files):
    """A lens design's STL as the shape: Mitsuba 3 gets <out>.ply beside the scene, pbrt-v4 the triangles inline."""
    d = files["dir"]
    run("lens", "example", "--size", "32", "--out", str(d / "ex"))
    run("lens", "design", "--source", str(d / "ex" / "circles.png"), "--target", str(d / "ex" / "panda.png"),
        "--facets", "4", "--microfacets", "2", "--lens-mm", "10", "--base-mm", "2", "--max-thickness-mm", "5",
        "--no-anneal", "--out", str(d / "lens"))
    out = d / "lens.xml"
    doc = run_json("export", "mitsuba3", "--measurement", str(files["measurement"]), "--mesh",
                   str(d / "lens" / "lens.stl"), "--out", str(out))
    root = ET.parse(out).getroot()
    shape = root.find("shape")
    assert shape.get("type") == "ply" and shape.find("string").get("value") == "lens.xml.ply"
    ply = (d / "lens.xml.ply").read_bytes()
    header = ply[:ply.index(b"end_header\n")].decode()
    assert "format binary_little_endian 1.0" in header
    assert "element face %d" % doc["mesh_triangles"] in header
    pb = d / "lens.pbrt"
    run("export", "pbrt-v4", "--measurement", str(files["measurement"]), "--mesh", str(d / "lens" / "lens.obj"),
        "--out", str(pb))
    shape = next(s for s in pbrt_statements(pb.read_text()) if s[0] == "Shape")
    assert len(shape[2]["integer indices"]) == 3 * doc["mesh_triangles"]  # the OBJ has the STL's triangles
    assert max(shape[2]["point3 P"][2::3]) == 0.0  # the top at z = 0, where the slab's top is
