"""AppTest: Building data (loads, measured data mapping, prices, comfort) with previews."""

from __future__ import annotations

from app import state


def _building(at):
    at.switch_page("views/building.py").run()
    assert not at.exception
    return at


def test_office_loads_preview_follows_the_schedule(study, h):
    at = _building(study)
    assert not h.errors(at)
    fig = h.figures(at)[0]
    conv = h.trace(fig, "intConGai_wes")
    # Sample: wes 25 m2, 20 W/m2 peak, convective share 0.4; the busiest office hour is 0.9 of
    # the peak (ASHRAE 90.1-style weekday profile) -> 25 * 20 * 0.4 * 0.9 = 180 W = 0.18 kW.
    assert abs(max(conv) - 0.18) < 1e-12
    # Nights and weekends hold 0.1 of the peak: 25 * 20 * 0.4 * 0.1 W = 0.02 kW.
    assert abs(min(conv) - 0.02) < 1e-12


def test_tariff_is_applied_and_previewed(study, h):
    at = _building(study)
    form = at.get("form")
    assert form  # the tariff lives in a form: nothing recomputes until "Apply"
    base = next(n for n in at.number_input if n.label == "Base price")
    base.set_value(0.2)
    next(b for b in at.button if b.label == "Apply the tariff").click().run()
    assert not h.errors(at)
    prices = at.session_state[state.SCENARIO].control.prices
    assert prices.base == 0.2 and prices.windows == [(16.0, 20.0, 5.0)]
    fig = next(f for f in h.figures(at) if f["layout"]["title"]["text"].startswith("Energy price"))
    price = h.trace(fig, "price")
    # Shown in $/kWh: the base and five times the base in the 18-21 h window.
    assert sorted({round(p, 12) for p in price}) == [0.2, 1.0]


def test_comfort_band_applies_to_every_zone(study, h):
    at = _building(study)
    lo = next(n for n in at.number_input if n.label == "Occupied, lowest")
    lo.set_value(21.0)
    next(b for b in at.button if b.label == "Apply the comfort band").click().run()
    assert not h.errors(at)
    comfort = at.session_state[state.SCENARIO].control.comfort
    assert comfort.occupied == (21.0, 25.0)
    fig = next(f for f in h.figures(at) if f["layout"]["title"]["text"].startswith("Comfort"))
    low = h.trace(fig, "comfort band")
    assert sorted(set(low)) == [16.0, 21.0]  # unoccupied and occupied lower bounds [degC]


def test_measured_csv_with_odd_headers_is_mapped(study, h):
    at = _building(study)
    path = h.DATA / "measured_odd_headers.csv"
    h.upload(at, "building.measured_csv", path)
    key = f"building.measured.map.{h.sha12(path)}"
    picks = {
        1: ("TZon_wes", "degF"),
        2: ("TZon_hal", "degC"),
        3: ("TZon_eas", "degF"),
        4: ("PHea_wes", "kW"),
    }
    for i, (var, unit) in picks.items():
        at.selectbox(key=f"{key}.{i}.var").select(var)
        at.selectbox(key=f"{key}.{i}.unit").select(unit)
    at.selectbox(key=f"building.measured.timefmt.{h.sha12(path)}").select("%m/%d/%Y %H:%M")
    at.run()
    assert not h.errors(at), h.errors(at)
    rows = next(m for m in at.metric if m.label == "Rows read")
    assert rows.value == "192"  # 193 data lines, one duplicate time stamp averaged
    words = h.texts(at)
    assert "duplicate" in words and "interpolated" in words
    fig = next(f for f in h.figures(at) if f["layout"]["title"]["text"] == "Measured data")
    west = h.trace(fig, "TZon_wes")
    # First row 71.2 degF = (71.2 - 32) * 5/9 degC.
    assert abs(west[0] - (71.2 - 32) * 5 / 9) < 1e-9
    at.button(key="building.use_measured").click().run()
    src = at.session_state[state.SCENARIO].sources["measured"]
    assert src.column_map["hall air temp (C)"].variable == "TZon_hal"


def test_unmapped_and_garbage_csv_get_sentences(study, h):
    at = _building(study)
    h.upload(at, "building.measured_csv", h.DATA / "prices_cents.csv")
    # Nothing suggested for a measured-data page: the page says what to do.
    assert any("No column is mapped" in w.value for w in at.warning)
    # a ZIP holding one CSV is a table now; an FMU uploaded as a table is not
    h.upload(at, "building.measured_csv", h.DATA / "fmu_by_mistake.csv")
    assert len(h.errors(at)) == 1
    assert h.errors(at)[0].startswith("fmu_by_mistake.csv: this is an FMU, not a table")
    assert not at.exception


def test_price_csv_upload_is_read_in_base_units(study, h):
    at = _building(study)
    path = h.DATA / "prices_cents.csv"
    h.upload(at, "building.prices_csv", path)
    key = f"building.prices.map.{h.sha12(path)}"
    assert at.selectbox(key=f"{key}.1.var").value == "price"
    assert at.selectbox(key=f"{key}.1.unit").value == "cents/kWh"
    assert not h.errors(at), h.errors(at)
    fig = next(f for f in h.figures(at) if f["layout"]["title"]["text"] == "Uploaded prices")
    # 12 and 60 cents/kWh in the file, shown in $/kWh.
    assert sorted({round(v, 12) for v in h.trace(fig, "price")}) == [0.12, 0.6]
    # a tariff unlike the file (0.2 $/kWh, x5 18-21 h), so the chart tells which one is used
    next(n for n in at.number_input if n.label == "Base price").set_value(0.2)
    next(b for b in at.button if b.label == "Apply the tariff").click().run()
    at.button(key="building.use_prices").click().run()
    sc = at.session_state[state.SCENARIO]
    assert sc.sources["prices"].original_name == path.name
    assert sc.control.prices.source == "prices"  # the runs price energy with the upload
    fig = next(f for f in h.figures(at) if f["layout"]["title"]["text"].startswith("Energy price"))
    assert "uploaded series prices_cents.csv" in fig["layout"]["title"]["text"]
    # the file covers the whole first week of the closed loop: 12 and 60 cents/kWh only
    assert sorted({round(v, 12) for v in h.trace(fig, "price")}) == [0.12, 0.6]
    assert "The runs use the energy price: sources.prices (prices_cents.csv) used from" in (
        h.texts(at)
    )
    # back to the tariff: the chart and the Scenario follow
    at.radio(key="building.price_from").set_value("the tariff below").run()
    assert at.session_state[state.SCENARIO].control.prices.source is None
    fig = next(f for f in h.figures(at) if f["layout"]["title"]["text"].startswith("Energy price"))
    assert sorted({round(v, 12) for v in h.trace(fig, "price")}) == [0.2, 1.0]


def test_constraints_csv_is_mapped_and_previewed(study, h):
    at = _building(study)
    path = h.DATA / "comfort_bounds_degC.csv"
    h.upload(at, "building.constraints_csv", path)
    key = f"building.constraints.map.{h.sha12(path)}"
    assert at.selectbox(key=f"{key}.1.var").value == "TZonMin_wes"
    at.selectbox(key=f"{key}.1.unit").select("degC")
    at.selectbox(key=f"{key}.2.unit").select("degC")
    at.run()
    assert not h.errors(at), h.errors(at)
    fig = next(f for f in h.figures(at) if f["layout"]["title"]["text"] == "Uploaded constraints")
    # The file's bounds in degC come back unchanged through K and the display conversion.
    assert sorted({round(v, 9) for v in h.trace(fig, "comfort band")}) == [15.0, 21.0]
    at.button(key="building.use_constraints").click().run()
    sc = at.session_state[state.SCENARIO]
    assert sc.sources["constraints"].original_name == path.name
    assert sc.control.comfort.source == "constraints"  # the runs are bounded by the upload
    assert not h.errors(at), h.errors(at)
    fig = next(
        f for f in h.figures(at) if f["layout"]["title"]["text"] == "Comfort band of zone wes"
    )
    # the first week of the closed loop: the file's bounds on 12-13 January (15 and 21 degC),
    # the set points after (16 unoccupied, 22 occupied)
    assert sorted({round(v, 9) for v in h.trace(fig, "comfort band")}) == [15.0, 16.0, 21.0, 22.0]
    assert "The runs use the comfort bounds of wes: sources.constraints" in h.texts(at)
    at.toggle(key="building.bounds_on").set_value(False).run()
    assert at.session_state[state.SCENARIO].control.comfort.source is None
    fig = next(
        f for f in h.figures(at) if f["layout"]["title"]["text"] == "Comfort band of zone wes"
    )
    assert sorted({round(v, 9) for v in h.trace(fig, "comfort band")}) == [16.0, 22.0]


def test_each_zone_can_have_its_own_set_points(study, h):
    at = _building(study)
    # hal (zone 2 of 3): occupied 20-23 degC; the others keep the band of the form
    at.number_input(key="building.hal.0").set_value(20.0)
    at.number_input(key="building.hal.1").set_value(23.0)
    next(b for b in at.button if b.label == "Apply the comfort band").click().run()
    assert not h.errors(at), h.errors(at)
    comfort = at.session_state[state.SCENARIO].control.comfort
    assert set(comfort.zones) == {"hal"} and comfort.zones["hal"].occupied == (20.0, 23.0)
    assert comfort.zones["hal"].unoccupied is None
    at.selectbox(key="building.band_zone").select("hal").run()
    fig = next(
        f for f in h.figures(at) if f["layout"]["title"]["text"] == "Comfort band of zone hal"
    )
    assert sorted(set(h.trace(fig, "comfort band"))) == [16.0, 20.0]  # unoccupied, occupied
    at.selectbox(key="building.band_zone").select("wes").run()
    fig = next(
        f for f in h.figures(at) if f["layout"]["title"]["text"] == "Comfort band of zone wes"
    )
    assert sorted(set(h.trace(fig, "comfort band"))) == [16.0, 22.0]
    # one bound of a pair alone is refused with a sentence
    at.number_input(key="building.eas.2").set_value(15.0)
    next(b for b in at.button if b.label == "Apply the comfort band").click().run()
    assert h.errors(at) == [
        "Zone eas, unoccupied: give both the lowest and the highest temperature, or neither "
        "(then the band above applies)."
    ]


def test_discomfort_price_is_labelled_in_the_objectives_unit(study, h):
    at = _building(study)
    weight = at.number_input(key="building.soft_weight")
    assert weight.label == "Price of discomfort [$/(K.h)]"  # the sample's cost problem
    assert weight.value == 3.6 and "3.6 is a sensible start" in weight.help
    weight.set_value(0.0)
    next(b for b in at.button if b.label == "Apply the comfort band").click().run()
    assert at.session_state[state.SCENARIO].control.comfort.soft_weight is None  # hard bounds
    at.switch_page("views/control.py").run()
    at.radio(key="control.problem").set_value("energy")
    next(b for b in at.button if b.label == "Apply the settings").click().run()
    assert "Hard comfort bounds" in h.texts(at)
    at.switch_page("views/building.py").run()
    assert at.number_input(key="building.soft_weight").label == "Price of discomfort [kWh/(K.h)]"
