"""The selected device's settings: every parameter (edited with the firmware's own ranges, set and
read back, saved on the device), stream rates, the estimator, and the reset/reboot commands.
Every request runs on the connection's worker; answers come back on the GUI thread."""

from __future__ import annotations

from typing import Callable, Dict, Optional

from PyQt5 import QtCore, QtGui, QtWidgets

from ..errors import StrapdownError
from ..parameter_schema import parameter_specs, stream_specs, validate
from ..protocol import dialect

# (SR_* parameter, message) of every stream, from the firmware's stream table.
STREAMS = [(stream.parameter, stream.message) for stream in stream_specs()]


def rate_text(interval_us: float) -> str:
    """SR_* interval (µs; 0 every estimator step; negative off) as a rate."""
    if interval_us < 0:
        return "off"
    if interval_us == 0:
        return "every step"
    return f"{1e6 / interval_us:.4g} Hz"


def interval_from_rate(text: str) -> float:
    """'off', 'every step' or a rate in Hz → the SR_* interval in µs."""
    t = text.strip().lower().removesuffix("hz").strip()
    if t in ("off", "-1"):
        return -1.0
    if t in ("every step", "every", "step", "0"):
        return 0.0
    try:
        hz = float(t)
    except ValueError:
        raise StrapdownError(f"{text.strip()!r} is not a rate", "give Hz (e.g. 50), 'every step' or 'off'") from None
    if not 0.1 <= hz <= 1e6:
        raise StrapdownError(f"{hz:g} Hz is not a stream rate", "give 0.1 Hz or more, 'every step' or 'off'")
    return round(1e6 / hz)


class DevicePanel(QtWidgets.QWidget):
    message = QtCore.pyqtSignal(str, bool)  # text, is an error

    NAME, VALUE, RANGE = range(3)

    def __init__(self, run_on_gui: Callable[[Callable[[], None]], None], parent=None):
        super().__init__(parent)
        self._run_on_gui = run_on_gui
        self._connection = None
        self._system: Optional[int] = None
        self._values: Dict[str, float] = {}
        self._filling = False
        layout = QtWidgets.QVBoxLayout(self)
        buttons = QtWidgets.QHBoxLayout()
        self.refresh_button = QtWidgets.QPushButton("Read parameters")
        self.save_button = QtWidgets.QPushButton("Save on device")
        self.reset_button = QtWidgets.QPushButton("Reset filter")
        self.reboot_button = QtWidgets.QPushButton("Reboot")
        self.estimator = QtWidgets.QComboBox()
        self.estimator.addItem("MEKF (gyro bias, disturbance rejection)", 0)
        self.estimator.addItem("AQUA-KF (Valenti 2016)", 1)
        buttons.addWidget(self.refresh_button)
        buttons.addWidget(self.save_button)
        buttons.addWidget(self.reset_button)
        buttons.addWidget(self.reboot_button)
        buttons.addStretch(1)
        buttons.addWidget(QtWidgets.QLabel("estimator"))
        buttons.addWidget(self.estimator)
        layout.addLayout(buttons)
        self.status = QtWidgets.QLabel("connect a device, then read its parameters")
        self.status.setWordWrap(True)
        layout.addWidget(self.status)
        split = QtWidgets.QSplitter(QtCore.Qt.Horizontal)
        self.table = QtWidgets.QTableWidget(0, 3)
        self.table.setHorizontalHeaderLabels(["parameter", "value", "range"])
        self.table.verticalHeader().setVisible(False)
        self.table.horizontalHeader().setSectionResizeMode(QtWidgets.QHeaderView.ResizeToContents)
        self.table.horizontalHeader().setStretchLastSection(True)
        split.addWidget(self.table)
        streams_box = QtWidgets.QGroupBox("Stream rates (on the device)")
        streams_layout = QtWidgets.QVBoxLayout(streams_box)
        self.streams = QtWidgets.QTableWidget(len(STREAMS), 2)
        self.streams.setHorizontalHeaderLabels(["message", "rate"])
        self.streams.verticalHeader().setVisible(False)
        self.streams.horizontalHeader().setSectionResizeMode(QtWidgets.QHeaderView.ResizeToContents)
        self.streams.horizontalHeader().setStretchLastSection(True)
        for row, (_, message) in enumerate(STREAMS):
            item = QtWidgets.QTableWidgetItem(message)
            item.setFlags(item.flags() & ~QtCore.Qt.ItemIsEditable)
            self.streams.setItem(row, 0, item)
            self.streams.setItem(row, 1, QtWidgets.QTableWidgetItem("—"))
        streams_layout.addWidget(self.streams)
        streams_layout.addWidget(QtWidgets.QLabel("Hz, 'every step' or 'off'"))
        split.addWidget(streams_box)
        split.setStretchFactor(0, 3)
        split.setSizes([600, 380])
        layout.addWidget(split, 1)
        self.refresh_button.clicked.connect(self.refresh)
        self.save_button.clicked.connect(self.save)
        self.reset_button.clicked.connect(self.reset_filter)
        self.reboot_button.clicked.connect(self.reboot)
        self.estimator.activated.connect(self._estimator_chosen)
        self.table.itemChanged.connect(self._parameter_edited)
        self.streams.itemChanged.connect(self._stream_edited)
        self.set_device(None, None)

    # -- which device --
    def set_device(self, connection, system: Optional[int]) -> None:
        changed = (connection, system) != (self._connection, self._system)
        self._connection, self._system = connection, system
        usable = connection is not None and system is not None and connection.can_send
        for w in (self.refresh_button, self.save_button, self.reset_button, self.reboot_button, self.estimator,
                  self.table, self.streams):
            w.setEnabled(usable)
        if changed:
            self._values.clear()
            self._fill()
            if connection is not None and not connection.can_send:
                self._say("a log is playing back: nothing can be sent to it", False)
            elif usable:
                self.refresh()

    # -- requests --
    def _request(self, what: str, request, on_result) -> None:
        if self._connection is None or self._system is None:
            self._say("no device selected", True)
            return
        connection, system = self._connection, self._system

        def done(result, error):
            def on_gui():
                if (connection, system) != (self._connection, self._system):
                    return  # the user moved on to another device meanwhile
                if error is not None:
                    self._say(f"{what}: {error}", True)
                else:
                    on_result(result)
            self._run_on_gui(on_gui)

        self._say(f"{what}…", False)
        connection.submit(lambda client: request(client, system), done)

    def refresh(self) -> None:
        def got(values):
            self._values = {name: value for name, (value, _type, _index) in values.items()}
            self._fill()
            self._say(f"{len(values)} parameters read from the device", False)
        self._request("reading the parameters", lambda c, s: c.parameters(s), got)

    def set_parameter(self, name: str, text: str) -> bool:
        """Validates and sends; False (with the reason shown) when refused here."""
        try:
            value = validate(name, text)
        except StrapdownError as exc:
            self._say(str(exc), True)
            self._fill()  # put the device's value back in the cell
            return False

        def echoed(echo):
            self._values[name] = echo.param_value
            self._fill()
            self._say(f"{name} = {parameter_specs()[name].format(echo.param_value)} on the device "
                      "(Save on device keeps it)", False)

        # The client sets and reads back; a refusal comes back with the device's own reason.
        self._request(f"setting {name}", lambda c, s: c.set(s, name, value), echoed)
        return True

    def save(self) -> None:
        self._request("saving", lambda c, s: c.save(s), lambda _: self._say("settings saved on the device", False))

    def reset_filter(self) -> None:
        mavlink = dialect()
        self._request("resetting the filter", lambda c, s: c.command(s, mavlink.MAV_CMD_STRAPDOWN_RESET_ESTIMATOR),
                      lambda ack: self._answered(ack, "filter reset", "the device refused the reset"))

    def reboot(self) -> None:
        mavlink = dialect()
        self._request("rebooting", lambda c, s: c.command(s, mavlink.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 1.0),
                      lambda ack: self._answered(ack, "rebooting the device", "the device refused to reboot"))

    def _answered(self, ack, done: str, refused: str) -> None:
        accepted = ack.result == dialect().MAV_RESULT_ACCEPTED
        self._say(done if accepted else refused, not accepted)

    def _estimator_chosen(self, index: int) -> None:
        self.set_parameter("SD_ESTIMATOR", str(self.estimator.itemData(index)))

    # -- the tables --
    def _fill(self) -> None:
        self._filling = True
        try:
            specs = parameter_specs()
            names = sorted(self._values)
            self.table.setRowCount(len(names))
            for row, name in enumerate(names):
                spec = specs.get(name)
                cells = [name, spec.format(self._values[name]) if spec else f"{self._values[name]:.7g}",
                         spec.describe_range() if spec else "?"]
                for column, text in enumerate(cells):
                    item = QtWidgets.QTableWidgetItem(text)
                    if column != self.VALUE:
                        item.setFlags(item.flags() & ~QtCore.Qt.ItemIsEditable)
                    self.table.setItem(row, column, item)
            for row, (name, _) in enumerate(STREAMS):
                self.streams.item(row, 1).setText(rate_text(self._values[name]) if name in self._values else "—")
                # A build lists only the streams it publishes (the Uno: no SCALED_IMU): once the
                # device's parameters are read, a stream it has no SR_* for is not offered.
                self.streams.setRowHidden(row, bool(self._values) and name not in self._values)
            if "SD_ESTIMATOR" in self._values:
                self.estimator.setCurrentIndex(max(0, self.estimator.findData(int(self._values["SD_ESTIMATOR"]))))
        finally:
            self._filling = False

    def row_of(self, name: str) -> int:
        for row in range(self.table.rowCount()):
            if self.table.item(row, self.NAME).text() == name:
                return row
        return -1

    def value_of(self, name: str) -> str:
        row = self.row_of(name)
        return "" if row < 0 else self.table.item(row, self.VALUE).text()

    def _parameter_edited(self, item: QtWidgets.QTableWidgetItem) -> None:
        if self._filling or item.column() != self.VALUE:
            return
        name = self.table.item(item.row(), self.NAME).text()
        self.set_parameter(name, item.text())

    def _stream_edited(self, item: QtWidgets.QTableWidgetItem) -> None:
        if self._filling or item.column() != 1:
            return
        name = STREAMS[item.row()][0]
        try:
            interval = interval_from_rate(item.text())
        except StrapdownError as exc:
            self._say(str(exc), True)
            self._fill()
            return
        self.set_parameter(name, f"{interval:.0f}")

    def _say(self, text: str, error: bool) -> None:
        palette = self.status.palette()
        palette.setColor(QtGui.QPalette.WindowText, QtGui.QColor("#b00020" if error else "#202020"))
        self.status.setPalette(palette)
        self.status.setText(text)
        self.message.emit(text, error)
