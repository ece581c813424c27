"""Settings are remembered in the config folder given by GINO_CONFIG_DIR."""

from gino_gui.settings import MAX_RECENT, Settings, config_dir


def test_config_dir_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("GINO_CONFIG_DIR", str(tmp_path / "cfg"))
    assert config_dir() == tmp_path / "cfg"


def test_settings_round_trip(tmp_path):
    s = Settings(geometry="abc", last_dir="/data", current_tab=3)
    for i in range(MAX_RECENT + 3):
        s.add_recent(tmp_path / f"run{i}.toml")
    s.save(tmp_path)
    back = Settings.load(tmp_path)
    assert back.geometry == "abc" and back.current_tab == 3 and back.last_dir == "/data"
    assert len(back.recent) == MAX_RECENT
    assert back.recent[0].endswith(f"run{MAX_RECENT + 2}.toml")


def test_recent_files_have_no_duplicates(tmp_path):
    s = Settings()
    s.add_recent(tmp_path / "a.toml")
    s.add_recent(tmp_path / "b.toml")
    s.add_recent(tmp_path / "a.toml")
    assert [p.rsplit("/", 1)[-1] for p in s.recent] == ["a.toml", "b.toml"]


def test_a_damaged_settings_file_gives_defaults(tmp_path):
    (tmp_path / "gui.json").write_text("{not json", encoding="utf-8")
    assert Settings.load(tmp_path) == Settings()
    (tmp_path / "gui.json").write_text('{"recent": 5, "geometry": "x"}', encoding="utf-8")
    assert Settings.load(tmp_path).recent == []
