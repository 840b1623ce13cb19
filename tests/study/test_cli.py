"""Bad input: one line on stderr, exit code 2."""

import pytest

from takeover.cli import main


@pytest.mark.parametrize("args, needle", [
    (["--participants", "1"], "participants"),
    (["--strategies", "baseline,warp"], "unknown strategy 'warp'"),
    (["--tasks", "A,Q"], "task"),
    (["--executor", "spark"], "executor"),
    (["--executor", "dask", "--scheduler", "tcp://127.0.0.1:9"], "scheduler: cannot reach"),
    (["--jobs", "0"], "jobs"),
])
def test_bad_input(tmp_path, capsys, args, needle):
    rc = main(["study", "--out", str(tmp_path / "o"), "--quiet", *args])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith("error: ") and needle in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()
