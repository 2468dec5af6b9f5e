from beclone.league.report import champion, worst_scripted_score


def _row(name, kind, role="", rating=0.0, vs=None):
    return {"name": name, "kind": kind, "role": role, "rating": rating, "vs_scripted": vs or {}}


def test_champion_is_the_best_worst_case_learned_member():
    rows = [
        _row("Idle", "scripted"),
        _row("bc", "bc", rating=500, vs={"Idle": {"w": 2, "d": 0, "l": 0}, "WorkerRush": {"w": 1, "d": 1, "l": 0}}),
        _row(
            "main-g1",
            "snapshot",
            "main",
            900,
            {"Idle": {"w": 2, "d": 0, "l": 0}, "WorkerRush": {"w": 0, "d": 0, "l": 2}},
        ),
        _row(
            "main-g2",
            "snapshot",
            "main",
            400,
            {"Idle": {"w": 2, "d": 0, "l": 0}, "WorkerRush": {"w": 2, "d": 0, "l": 0}},
        ),
        _row("exploiter-g1", "snapshot", "exploiter", 2000, {"WorkerRush": {"w": 2, "d": 0, "l": 0}}),
    ]
    assert worst_scripted_score(rows[1]) == 0.75
    assert champion(rows)["name"] == "main-g2"  # exploiters are not candidates, ratings only break ties
    rows[3]["vs_scripted"]["WorkerRush"] = {"w": 1, "d": 1, "l": 0}
    assert champion(rows)["name"] == "bc"  # same worst case (75%), higher rating
    assert champion([_row("Idle", "scripted"), _row("bc", "bc")]) is None
