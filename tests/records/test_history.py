"""The campaign history: one row per campaign with its verdict and headline figures."""

from bench.records.history import Entry, History, key_figures


def test_rows_carry_each_sections_headline_figures_and_a_resumed_campaign_updates_its_row(tmp_path):
    history = History(tmp_path / "history.sqlite")
    figures = [("max_abs_gyro_bias_dph", 0.3), ("max_abs_accel_bias_ug", 700.0), ("table_azimuth_offset_deg", 0.08),
               *(("max_gyro_arw_deg_rth", v) for v in (0.0016, 0.0017, 0.0015)),
               ("max_gyro_bias_instability_dph", 0.001), (None, 5.0)]
    results = {"verdict": "FAIL", "measurements": [{"name": f"m{i}", "value": v, "figure": f}
                                                   for i, (f, v) in enumerate(figures)]}
    history.add(Entry("reports/U1/a", "U1", "calibration", "20261213T200000Z", "", "UNFINISHED", {}))
    history.add(Entry("reports/U1/a", "U1", "calibration", "20261213T200000Z", "20261213T210000Z", "FAIL",
                      key_figures(results)))
    rows = history.entries()
    assert len(rows) == 1 and rows[0].verdict == "FAIL"
    assert rows[0].key_figures == {"max_abs_gyro_bias_dph": 0.3, "max_abs_accel_bias_ug": 700.0,
                                   "table_azimuth_offset_deg": 0.08, "max_gyro_arw_deg_rth": 0.0017,
                                   "max_gyro_bias_instability_dph": 0.001}
    assert key_figures(None) == {}
