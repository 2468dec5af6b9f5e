"""The backend protocol lives apart: the backends and the report never import the scheduler."""

import subprocess
import sys

from beclone.league import backend, run


def test_backends_and_the_report_do_not_import_the_scheduler():
    code = (
        "import sys; import beclone.league.stages, beclone.league.report, beclone.league.evaluation; "
        "print('beclone.league.run' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_the_scheduler_speaks_the_backend_modules_types():
    assert run.GameOutcome is backend.GameOutcome and run.TrainRequest is backend.TrainRequest
    assert run.SELF == backend.SELF == "self"
    assert {"dataset_matches", "train", "evaluate", "ratings"} <= set(dir(backend.Backend))
