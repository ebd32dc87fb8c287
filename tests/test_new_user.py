"""What a new user hit, each fixed: one line and exit 2 (or the expected output), nothing lost."""

import pytest

from somrl.cli import main

TINY = ["--case", "1", "--units", "4", "--versions", "1,6", "--runs", "2"]  # 2 cells


def test_calibrate_makes_the_study_folder_and_leaves_no_lock_file(tmp_path, capsys):
    study = tmp_path / "results" / "one-trailer.journal"
    assert main(["calibrate", "--study", str(study), "--trials", "1", *TINY, "--no-progress"]) == 0
    assert study.is_file() and study.stat().st_size > 0
    assert sorted(p.name for p in study.parent.iterdir()) == ["one-trailer.journal"]
    (tmp_path / "afile").write_text("")
    assert main(["calibrate", "--study", str(tmp_path / "afile" / "s.journal"), *TINY]) == 2
    assert "study: cannot create the folder" in capsys.readouterr().err


def test_ctrl_c_in_calibrate_says_what_was_kept(tmp_path, capsys, monkeypatch):
    import somrl.calibrate.study as study_module

    study = tmp_path / "s.journal"
    assert main(["calibrate", "--study", str(study), "--trials", "1", *TINY, "--no-progress"]) == 0
    capsys.readouterr()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(study_module, "run_study", interrupted)
    assert main(["calibrate", "--study", str(study), "--trials", "1", "--no-progress"]) == 130
    err = capsys.readouterr().err
    assert f"interrupted: the finished trials are kept in {study}; the same command resumes" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.journal"]
    # a new study interrupted before its first trial leaves nothing behind
    new = tmp_path / "new.journal"
    assert main(["calibrate", "--study", str(new), "--trials", "1", *TINY, "--no-progress"]) == 130
    assert "no trial finished; the same command starts again" in capsys.readouterr().err
    assert not new.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["s.journal"]


def test_a_scheduler_that_is_not_dask_is_one_line_within_the_timeout(tmp_path, capsys):
    import http.server
    import threading
    import time

    pytest.importorskip("distributed")
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        start = time.monotonic()
        code = main(["reproduce", "--out", str(tmp_path / "g"), "--engine", "dask", "--scheduler",
                     f"tcp://127.0.0.1:{server.server_address[1]}", "--no-progress"])
        elapsed = time.monotonic() - start
    finally:
        server.shutdown()
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and err.startswith("somrl: error: scheduler:"), err
    assert elapsed < 12.0  # the engine's 10 s, and the start-up around it
    assert not (tmp_path / "g").exists()
