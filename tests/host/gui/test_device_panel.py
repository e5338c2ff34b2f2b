"""Parameters from the window: an edit reaches the virtual board and is read back; an invalid one
is refused with a message and nothing is sent; save, reset filter and stream rates."""

import pytest

from strapdown.gui.device_panel import STREAMS, DevicePanel, interval_from_rate, rate_text
from strapdown.errors import StrapdownError


def _panel(live, qtbot):
    live.tabs.setCurrentIndex(3)
    panel = live.device_panel
    qtbot.waitUntil(lambda: panel.value_of("MEKF_ACC_TAU") != "", timeout=10000)
    return panel


def _edit(panel, name, text):
    panel.table.item(panel.row_of(name), panel.VALUE).setText(text)  # as the user types it


def test_an_edit_reaches_the_board_and_is_read_back(live, qtbot):
    panel = _panel(live, qtbot)
    assert panel.value_of("MEKF_ACC_TAU") == "3"  # the firmware's default
    _edit(panel, "MEKF_ACC_TAU", "2.5")
    qtbot.waitUntil(lambda: "MEKF_ACC_TAU = 2.5 on the device" in panel.status.text(), timeout=8000)
    assert panel.value_of("MEKF_ACC_TAU") == "2.5"
    # Read back independently over the link: a fresh PARAM_REQUEST_READ.
    connection, system = live.selected
    assert connection.client.get(system, "MEKF_ACC_TAU").param_value == pytest.approx(2.5)
    panel.save()
    qtbot.waitUntil(lambda: panel.status.text() == "settings saved on the device", timeout=8000)


def test_an_invalid_edit_is_refused_with_a_message_and_nothing_is_sent(live, qtbot):
    panel = _panel(live, qtbot)
    connection, system = live.selected
    for text, reason in (("500", "MEKF_ACC_TAU=500 is out of range"), ("fast", "'fast' is not a number")):
        _edit(panel, "MEKF_ACC_TAU", text)
        assert reason in panel.status.text()
        assert panel.value_of("MEKF_ACC_TAU") == "3"  # the cell shows the device's value again
    assert connection.client.get(system, "MEKF_ACC_TAU").param_value == pytest.approx(3.0)


def test_estimator_choice_reset_filter_and_stream_rate(live, qtbot):
    panel = _panel(live, qtbot)
    panel.estimator.setCurrentIndex(1)
    panel.estimator.activated.emit(1)  # as a user's choice does
    qtbot.waitUntil(lambda: live.readout.values["estimator"].text() == "AQUA-KF", timeout=8000)
    panel.reset_filter()
    qtbot.waitUntil(lambda: panel.status.text() == "filter reset", timeout=8000)
    row = [name for name, _ in STREAMS].index("SR_EST_STATUS")
    panel.streams.item(row, 1).setText("50 Hz")
    qtbot.waitUntil(lambda: panel.value_of("SR_EST_STATUS") == "20000", timeout=8000)
    assert panel.streams.item(row, 1).text() == "50 Hz"
    device = live.selected_telemetry()
    qtbot.wait(1500)
    t = device.series("execution_time")[-40:, 0]
    assert (t[-1] - t[0]) / (len(t) - 1) == pytest.approx(0.02, rel=0.15)


def test_rates_and_intervals():
    assert rate_text(-1) == "off" and rate_text(0) == "every step" and rate_text(1e5) == "10 Hz"
    assert interval_from_rate("off") == -1 and interval_from_rate("every step") == 0
    assert interval_from_rate(" 250 hz") == 4000
    with pytest.raises(StrapdownError, match="not a rate"):
        interval_from_rate("often")


def test_reboot_restarts_the_board_from_its_stored_settings(live, qtbot):
    panel = _panel(live, qtbot)
    _edit(panel, "MEKF_MAG_TAU", "45")  # set, not saved (the default is 30)
    qtbot.waitUntil(lambda: panel.value_of("MEKF_MAG_TAU") == "45", timeout=8000)
    panel.reboot()
    qtbot.waitUntil(lambda: panel.status.text() == "rebooting the device", timeout=8000)
    qtbot.wait(300)
    panel.refresh()
    qtbot.waitUntil(lambda: "parameters read" in panel.status.text(), timeout=8000)
    assert panel.value_of("MEKF_MAG_TAU") == "30"  # the unsaved edit is gone: it restarted
    assert panel.value_of("MEKF_ACC_TAU") == "3"


def test_a_stream_the_device_does_not_list_is_not_offered(qtbot):
    """The Uno's build publishes no SCALED_IMU and lists no SR_SCALED_IMU: once a device's
    parameters are read, only the streams it lists are shown (before, all of them, with "—")."""
    panel = DevicePanel(lambda call: call())
    qtbot.addWidget(panel)
    names = [name for name, _ in STREAMS]
    assert "SR_SCALED_IMU" in names
    assert not any(panel.streams.isRowHidden(row) for row in range(len(names)))  # nothing read yet
    panel._values = {name: 20000.0 for name in names if name != "SR_SCALED_IMU"}  # as refresh() keeps them
    panel._fill()
    hidden = [names[row] for row in range(len(names)) if panel.streams.isRowHidden(row)]
    assert hidden == ["SR_SCALED_IMU"]
    assert panel.streams.item(names.index("SR_HIGHRES_IMU"), 1).text() == "50 Hz"
