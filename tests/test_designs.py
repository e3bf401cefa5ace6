"""Device definitions: the shipped files hold Table I, and bad files fail clearly."""
from __future__ import annotations

import tomllib

import pytest

from paretoexo.config import designs_dir
from paretoexo.design.designs import available_designs, load_design, parse_quantity
from paretoexo.errors import InputError

BI = designs_dir() / "bi-articular.toml"
MONO = designs_dir() / "mono-articular.toml"


def test_shipped_designs_are_the_four_devices():
    names = {load_design(p).name for p in available_designs()}
    assert names == {"bi-articular", "mono-articular", "mono-articular-knee-upper-thigh",
                     "mono-articular-knee-upper-shank"}


@pytest.mark.parametrize("path, config, waist, thigh, thigh_com", [
    (BI, "bi", 4.5, 1.0, 0.23),
    (MONO, "mono", 3.0, 2.5, 0.30),
])
def test_table_one_values(path, config, waist, thigh, thigh_com):
    d = load_design(path)
    assert d.config == config
    assert d.segments["waist"].mass == pytest.approx(waist)
    assert d.segments["waist"].alpha == pytest.approx(0.045)
    th, sh = d.segments["thigh"], d.segments["shank"]
    assert th.mass == pytest.approx(thigh)
    assert th.com_from_hip(thigh_length=0.41) == pytest.approx(thigh_com)
    assert (th.alpha, th.beta, th.gamma) == pytest.approx((0.075, -0.74, 1.81))
    assert sh.mass == pytest.approx(0.9)
    # shank CoM = 0.18 m + l_thigh, for any thigh length
    assert sh.com_from_hip(thigh_length=0.41) == pytest.approx(0.59)
    assert sh.com_from_hip(thigh_length=0.37) == pytest.approx(0.55)
    assert (sh.alpha, sh.beta, sh.gamma) == pytest.approx((0.076, 0.637, 0.409))
    for act in d.actuators.values():
        assert act.peak_motor_torque == 2.0
        assert act.motor_inertia == pytest.approx(5.06e-4)


def test_placement_variants_carry_the_reference_codes_numbers():
    mono = load_design(MONO)
    thigh = load_design("mono-articular-knee-upper-thigh")
    shank = load_design("mono-articular-knee-upper-shank")
    # one side: waist 3.0, thigh 2.5 (links 1.0 + knee unit 1.5), shank 0.9 kg
    assert mono.total_mass == pytest.approx(2 * (3.0 + 2.5 + 0.9))
    # upper thigh: the thigh's 2.5 kg at 0.20 m from the hip
    assert thigh.segments["thigh"].mass == pytest.approx(2.5)
    assert {p.com_offset for p in thigh.segments["thigh"].parts} == {0.20}
    assert thigh.total_mass == pytest.approx(mono.total_mass)
    # upper shank: thigh 1.0 kg at 0.23 m, shank 0.9 + 1.5 kg at 0.13 m below the knee
    assert shank.segments["thigh"].mass == pytest.approx(1.0)
    assert shank.segments["thigh"].com_from_hip(0.4) == pytest.approx(0.23)
    assert shank.segments["shank"].mass == pytest.approx(2.4)
    assert shank.segments["shank"].com_from_hip(0.4) == pytest.approx(0.4 + 0.13)
    assert shank.segments["waist"].mass == pytest.approx(3.0)
    for design in (mono, thigh, shank, load_design(BI)):
        assert design.penalty.model == "paper"
        assert design.penalty.nominal_inertia_kg_m2 == pytest.approx(2.52)
    assert shank.actuators["knee"].reflected_inertia_on == "shank"
    assert mono.actuators["knee"].reflected_inertia_on == "thigh"
    bi = load_design(BI)
    assert (bi.actuators["hip"].reflected_inertia_on,
            bi.actuators["knee"].reflected_inertia_on) == ("thigh", "shank")
    assert bi.total_mass == pytest.approx(2 * (4.5 + 1.0 + 0.9))


def test_leg_masses_says_how_often_each_mass_counts(tmp_path):
    per_leg = load_design(BI)
    assert per_leg.leg_masses == "per leg"
    assert per_leg.added_mass("waist") == pytest.approx(9.0)
    assert per_leg.added_mass("thigh") == pytest.approx(2.0)
    assert per_leg.per_leg_fraction() == 1.0
    totals = load_design(_edited(tmp_path, 'leg_masses = "per leg"', 'leg_masses = "both legs"'))
    assert totals.added_mass("waist") == pytest.approx(4.5)
    assert totals.added_mass("shank") == pytest.approx(0.9)
    assert totals.per_leg_fraction() == 0.5


def test_penalty_table_defaults(tmp_path):
    text = BI.read_text()
    start = text.index("[penalty]")
    bare = tmp_path / "bare.toml"
    bare.write_text(text[:start] + text[text.index("[actuator]"):])
    model = load_design(bare).penalty
    assert (model.model, model.nominal_inertia, model.nominal_inertia_kg_m2,
            model.inertia_offset) == ("paper", "fixed", 2.52, "eq9")
    assert not model.needs_subject
    path = tmp_path / "explicit.toml"
    path.write_text(text[:start] + '[penalty]\nmodel = "explicit"\n\n'
                    + text[text.index("[actuator]"):])
    explicit = load_design(path).penalty
    assert (explicit.model, explicit.nominal_inertia, explicit.inertia_offset) == (
        "explicit", "subject leg", "eq9")
    assert explicit.needs_subject
    path.write_text(text.replace('nominal_inertia = "2.52 kg m^2"', 'nominal_inertia = "segment"'))
    assert load_design(path).penalty.nominal_inertia == "segment"
    path.write_text(text.replace('nominal_inertia = "2.52 kg m^2"',
                                 'nominal_inertia = "1.9 kg*m^2"'))
    assert load_design(path).penalty.nominal_inertia_kg_m2 == pytest.approx(1.9)


def test_transmission_ratio_and_reflected_inertia():
    act = load_design(BI).actuators["knee"]
    assert act.transmission_ratio(40.0) == pytest.approx(20.0)
    assert act.reflected_inertia(40.0) == pytest.approx(400 * 5.06e-4)


# -- validation ------------------------------------------------------------------------


def _edited(tmp_path, old: str, new: str, source=BI):
    text = source.read_text()
    assert old in text, old
    path = tmp_path / "edited.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new, field, words", [
    ('mass = "4.5 kg"', 'mass = "4.5 lb"', "segments.waist.parts[0].mass",
     "has unit 'lb'; expected kg"),
    ('mass = "1.0 kg"', 'mass = "-1.0 kg"', "segments.thigh.parts[0].mass",
     "cannot be negative"),
    ('mass = "1.0 kg"', 'mass = 1.0', "segments.thigh.parts[0].mass",
     "expected a quantity with its unit"),
    ('com = "0.23 m"', 'com = "23 cm"', "segments.thigh.parts[0].com",
     "has unit 'cm'; expected m"),
    ('motor_inertia = "5.06e-4 kg m^2"', 'motor_inertia = "5.06 g cm^2"',
     "actuator.motor_inertia", "expected kg m^2"),
    ('peak_motor_torque = "2 N m"', 'peak_motor_torque = "0 N m"',
     "actuator.peak_motor_torque", "must be positive"),
    ('beta = -0.74\n', '', "segments.thigh.beta", "missing"),
    ('config = "bi"', 'config = "tri"', "config", "expected one of 'mono', 'bi'"),
    ('from = "hip"', 'from = "ankle"', "segments.thigh.parts[0].from",
     "expected one of 'hip', 'knee'"),
    ('reflected_inertia_on = "thigh"', 'reflected_inertia_on = "waist"',
     "actuators.hip.reflected_inertia_on", "expected one of 'thigh', 'shank'"),
    ('gamma = 1.81', 'gamma = 1.81\ndelta = 2', "segments.thigh.delta", "unknown field"),
    ('leg_masses = "per leg"', 'leg_masses = "left"', "leg_masses", "expected one of"),
    ('gamma = 1.81', 'gama = 1.81', "segments.thigh.gama",
     "unknown field (did you mean 'gamma'?)"),
    ('[penalty]', '[penalties]', "penalties", "unknown field (did you mean 'penalty'?)"),
    ('model = "paper"', 'model = "papr"', "penalty.model",
     "is 'papr'; expected one of 'paper', 'explicit' (did you mean 'paper'?)"),
    ('inertia_offset = "eq9"', 'inertia_ofset = "eq9"', "penalty.inertia_ofset",
     "unknown field (did you mean 'inertia_offset'?)"),
    ('inertia_offset = "eq9"', 'inertia_offset = "eq 9"', "penalty.inertia_offset",
     "expected one of 'eq9', 'zero_at_nominal' (did you mean 'eq9'?)"),
    ('nominal_inertia = "2.52 kg m^2"', 'nominal_inertia = "subject legs"',
     "penalty.nominal_inertia", "or one of 'subject leg', 'segment' (did you mean "
     "'subject leg'?)"),
    ('nominal_inertia = "2.52 kg m^2"', 'nominal_inertia = "2.52 kg"',
     "penalty.nominal_inertia", "has unit 'kg'; expected kg m^2"),
    ('nominal_inertia = "2.52 kg m^2"', 'nominal_inertia = "0 kg m^2"',
     "penalty.nominal_inertia", "must be positive"),
    ('nominal_inertia = "2.52 kg m^2"', 'nominal_inertia = 2.52',
     "penalty.nominal_inertia", "expected a quantity like"),
])
def test_bad_field_names_file_and_field(tmp_path, old, new, field, words):
    path = _edited(tmp_path, old, new)
    with pytest.raises(InputError) as err:
        load_design(path)
    message = str(err.value)
    assert message.startswith(f"{path}, {field}: "), message
    assert words in message


def test_missing_table_and_file(tmp_path):
    text = BI.read_text()
    cut = text[:text.index("[segments.shank]")]
    path = tmp_path / "noshank.toml"
    path.write_text(cut)
    with pytest.raises(InputError, match=r"noshank.toml, segments.shank: missing"):
        load_design(path)
    with pytest.raises(InputError, match="no such design file"):
        load_design(tmp_path / "absent.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(InputError, match="bad.toml: is not valid TOML"):
        load_design(bad)


def test_parse_quantity_accepts_si_spellings_only():
    assert parse_quantity("5.06e-4 kg*m^2", "kg m^2", "f", "x") == pytest.approx(5.06e-4)
    assert parse_quantity("2 Nm", "N m", "f", "x") == 2.0
    assert parse_quantity(" .5 m ", "m", "f", "x") == 0.5
    with pytest.raises(InputError, match="f, x: has unit 'mm'; expected m"):
        parse_quantity("500 mm", "m", "f", "x")
    with pytest.raises(InputError, match="expected a quantity"):
        parse_quantity("kg 4", "kg", "f", "x")
    with pytest.raises(InputError, match="expected a quantity"):
        parse_quantity(True, "kg", "f", "x")


def test_every_table_one_number_is_in_the_files():
    """The raw text carries the paper's numbers (nothing computed into the file)."""
    for path in (BI, MONO):
        doc = tomllib.loads(path.read_text())
        assert doc["actuator"] == {"peak_motor_torque": "2 N m",
                                   "motor_inertia": "5.06e-4 kg m^2"}
        assert doc["segments"]["shank"]["parts"][0]["com"] == "0.18 m"
        assert doc["segments"]["shank"]["parts"][0]["from"] == "knee"


# -- the actuator catalogue (designs/actuators/*.toml) -----------------------------------------

#: The shipped catalogue's real modules, as their data sheets state them: (peak torque at the
#: output N m, gear ratio, rotor inertia g cm^2, weight g).
DATA_SHEETS = {"cubemars-ak70-10": (24.8, 10, 753.4788, 621),
               "cubemars-ak80-64": (120.0, 64, 564.5, 850)}


def test_catalogue_modules_are_their_data_sheets_in_si_units():
    from paretoexo.design.actuators import load_catalogue

    catalogue = load_catalogue()
    assert {"paper-module", *DATA_SHEETS} <= set(catalogue)
    for name, (output, ratio, inertia_g_cm2, weight_g) in DATA_SHEETS.items():
        module = catalogue[name]
        # 1 g cm^2 = 1e-3 kg x 1e-4 m^2; 1 g = 1e-3 kg; a motor-side torque = output / ratio
        assert module.motor_inertia == pytest.approx(inertia_g_cm2 * 1e-3 * 1e-4, rel=1e-12)
        assert module.mass == pytest.approx(weight_g * 1e-3, rel=1e-12)
        assert module.peak_motor_torque == pytest.approx(output / ratio, rel=1e-12)
        assert (module.peak_output_torque, module.gear_ratio) == (output, ratio)
        assert "https://www.cubemars.com/" in module.source
        for figure in (f"{output:g} N m", f"{ratio}:1", f"{weight_g} g", f"{inertia_g_cm2} g cm^2"):
            assert figure in module.source, (name, figure)
    for module in catalogue.values():
        assert module.source.strip() and module.peak_motor_torque > 0


def test_a_geared_module_reflects_both_ratios():
    """A 50 N m cap on the AK70-10: external ratio 50 / 24.8 after the built-in 10:1, so the
    rotor sees N = 10 x 50 / 24.8 and reflects N^2 J."""
    from paretoexo.design.actuators import load_catalogue, with_actuator
    from paretoexo.design.designs import Design

    module = load_catalogue()["cubemars-ak70-10"]
    n = 10 * 50 / 24.8
    design = load_design(BI)
    act = design.actuators["hip"]
    assert isinstance(design, Design)
    swapped = type(act)(**{**act.__dict__, "peak_motor_torque": module.peak_motor_torque,
                           "motor_inertia": module.motor_inertia})
    assert swapped.reflected_inertia(50.0) == pytest.approx(n ** 2 * 753.4788e-7, rel=1e-9)
    # in the shipped designs it replaces the paper's 1.5 kg module: per side both bi modules
    # sit at the waist, 4.5 + 2 x (0.621 - 1.5) kg, and every joint reflects the new inertia
    light = with_actuator(design, module)
    assert light.segments["waist"].mass == pytest.approx(4.5 + 2 * (0.621 - 1.5), abs=1e-12)
    assert light.segments["thigh"].mass == pytest.approx(1.0, abs=1e-12)
    assert light.actuators["knee"].reflected_inertia(50.0) == pytest.approx(
        n ** 2 * 753.4788e-7, rel=1e-9)
    mono = with_actuator(load_design(MONO), module)
    assert mono.segments["thigh"].mass == pytest.approx(2.5 + 0.621 - 1.5, abs=1e-12)
    assert mono.segments["waist"].mass == pytest.approx(3.0 + 0.621 - 1.5, abs=1e-12)


@pytest.mark.parametrize("entry, field, message", [
    ({"motor_inertia": "753.4788 g cm^2"}, "motor_inertia", r"expected kg m\^2"),
    ({"gear_ratio": None}, "gear_ratio", "missing; peak_output_torque needs it"),
    ({"gear_ratio": "10:1"}, "gear_ratio", "expected a plain number"),
    ({"gear_ratio": 0.5}, "gear_ratio", "at least 1"),
    ({"peak_output_torque": "24.8 kg"}, "peak_output_torque", "expected N m"),
    ({"peak_motor_torque": "3 N m"}, "peak_motor_torque", "peak_output_torque / gear_ratio"),
    ({"mass": "621 g"}, "mass", "expected kg"),
])
def test_bad_catalogue_entries_name_the_field(entry, field, message):
    from paretoexo.design.actuators import parse_actuator

    doc = {"name": "m", "source": "a data sheet", "peak_output_torque": "24.8 N m",
           "gear_ratio": 10, "motor_inertia": "7.5e-5 kg m^2", "mass": "0.621 kg"}
    doc.update(entry)
    doc = {k: v for k, v in doc.items() if v is not None}
    with pytest.raises(InputError, match=message) as err:
        parse_actuator(doc, "m.toml")
    assert err.value.field == field and err.value.source == "m.toml"


def test_a_geared_entry_may_state_the_motor_side_torque_too():
    from paretoexo.design.actuators import parse_actuator

    module = parse_actuator({"name": "m", "source": "a data sheet", "peak_motor_torque": "2.48 N m",
                             "peak_output_torque": "24.8 N m", "gear_ratio": 10,
                             "motor_inertia": "7.5e-5 kg m^2"}, "m.toml")
    assert module.peak_motor_torque == pytest.approx(2.48) and module.gear_ratio == 10
