"""Main window: menus, tabs in workflow order, settings, unsaved-changes question, errors."""

from PySide6.QtWidgets import QMessageBox

from gino_gui import main_window
from gino_gui.dialogs import message
from gino_gui.settings import Settings

TAB_ORDER = ["Data", "Calibration", "Static & denoising", "Alignment", "Integration",
             "Results", "Export"]


def _menu_texts(window):
    out = {}
    for action in window.menuBar().actions():
        out[action.text().replace("&", "")] = [a.text().replace("&", "")
                                               for a in action.menu().actions() if a.text()]
    return out


def test_menus_and_tabs_in_workflow_order(window):
    menus = _menu_texts(window)
    assert menus["File"] == ["New run", "Open run file or project…", "Open recent",
                             "Save project", "Save project as…", "Save run file as…",
                             "Export…", "Process several runs…", "Quit"]
    assert menus["Help"] == ["Documentation", "Help on this tab", "About GINO"]
    tabs = [window.tabs.tabText(i).replace("&&", "&") for i in range(window.tabs.count())]
    assert tabs == TAB_ORDER
    assert window.progress.isHidden() and window.cancel_button.isHidden()


def test_layout_and_tab_are_remembered(qtbot, window, tmp_path):
    window.resize(900, 700)
    window.tabs.setCurrentIndex(4)
    window.close()
    saved = Settings.load()
    assert saved.current_tab == 4 and saved.geometry
    again = main_window.MainWindow()
    qtbot.addWidget(again)
    assert again.tabs.currentIndex() == 4


def test_closing_with_unsaved_changes_asks(qtbot, window, monkeypatch):
    asked = []

    def cancel(parent):
        asked.append(True)
        return QMessageBox.StandardButton.Cancel

    monkeypatch.setattr(main_window, "ask_unsaved", cancel)
    window.session.events.settings.emit()
    assert window.windowTitle().startswith("* ")
    assert not window.close()
    assert asked and window.isVisible()
    monkeypatch.setattr(main_window, "ask_unsaved",
                        lambda parent: QMessageBox.StandardButton.Discard)
    assert window.close()


def test_a_clean_window_closes_without_asking(window, monkeypatch):
    monkeypatch.setattr(main_window, "ask_unsaved", lambda parent: 1 / 0)
    assert window.close()


def test_a_bad_run_file_shows_a_message_and_keeps_the_session(window, tmp_path, gui_env,
                                                              monkeypatch):
    monkeypatch.setattr(message, "RAISE", False)
    window.session.run["processing"]["engine"] = "seed-batch"
    bad = tmp_path / "bad.toml"
    bad.write_text("[imu]\nfile = 'imu.txt'\n[[gnss]]\nfile = 'a.pos'\nlever_arm_m = [1, 2]\n",
                   encoding="utf-8")
    window.open_path(bad)
    assert len(gui_env) == 1
    box = gui_env[0]
    assert box.text() == "Could not open the file."
    assert "gnss[1].lever_arm_m" in box.informativeText()
    assert "Traceback" not in box.detailedText()
    assert window.session.run["processing"]["engine"] == "seed-batch"


def test_a_missing_file_is_reported(window, tmp_path, gui_env, monkeypatch):
    monkeypatch.setattr(message, "RAISE", False)
    window.open_path(tmp_path / "nothing.toml")
    assert "nothing.toml" in gui_env[0].informativeText()


def test_recent_files_menu_lists_opened_files(window, tmp_path):
    window._remember(tmp_path / "one.toml")
    window._remember(tmp_path / "two.h5")
    names = [a.text().rsplit("/", 1)[-1] for a in window.recent_menu.actions()]
    assert names == ["two.h5", "one.toml"]


def test_a_tab_that_fails_to_update_is_reported_and_the_others_still_update(
        window, gui_env, monkeypatch):
    from gino_gui.state.static import StaticState
    monkeypatch.setattr(message, "RAISE", False)
    seen = []
    monkeypatch.setattr(StaticState, "denoise", property(lambda self: 1 / 0))
    monkeypatch.setattr(window.tab_pages["export"].form, "refresh", lambda: seen.append(1))
    window.session.events.settings.emit()
    assert gui_env[-1].text() == "Could not update the Static & denoising tab."
    assert seen == [1]


def test_the_window_fits_a_laptop_screen(loaded):
    """1366 x 768 (a field laptop) less a task bar and a title bar: the long forms
    (Integration, Alignment, the Static pages) scroll instead of setting the window's
    minimum height (875 pixels before)."""
    for index in range(loaded.tabs.count()):
        loaded.tabs.setCurrentIndex(index)
        hint = loaded.minimumSizeHint()
        assert hint.width() <= 1366 and hint.height() <= 698, (loaded.tabs.tabText(index), hint)
