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


def test_the_worst_case_is_the_worst_bot_map_pair_and_the_curve_lists_each_member():
    from beclone.league.report import curve_lines, worst_pair

    def cell(w, d, lost):
        return {"w": w, "d": d, "l": lost}

    vs = {"Idle": cell(4, 0, 0), "WorkerRush": cell(3, 1, 0)}
    bc = _row("bc", "bc", vs=vs) | {
        "by_map": {
            "a": {"Idle": cell(2, 0, 0), "WorkerRush": cell(2, 0, 0), "main-g1": cell(0, 0, 2)},
            "b": {"Idle": cell(2, 0, 0), "WorkerRush": cell(1, 1, 0)},
        }
    }
    w = worst_pair(bc)
    # a draw is not a win; games against learned members are left out
    assert w == {"rate": 0.5, "pairs": 4, "swept": 3, "won": 7, "games": 8, "worst": [("WorkerRush", "b")]}
    # over the maps WorkerRush scores 88%: only the pair shows the 50%
    assert worst_scripted_score(bc) == 0.875
    lines = curve_lines([_row("Idle", "scripted") | {"by_map": {}}, bc, _row("bc-d1", "bc") | {"by_map": {}}])
    assert len(lines) == 3 and lines[2].split()[:5] == ["bc", "7/8", "50%", "3/4", "WorkerRush"]
    assert curve_lines([_row("Idle", "scripted") | {"by_map": {}}]) == []


def test_status_and_report_share_the_worst_case_rows_status_names_three_pairs():
    from beclone.league.report import worst_case_rows

    lost = {"w": 0, "d": 0, "l": 2}
    bots = ["Idle", "LightRush", "HeavyRush", "RangedRush", "WorkerRush"]
    bc = _row("bc", "bc", vs={b: lost for b in bots}) | {"by_map": {"a": {b: lost for b in bots}}}
    full = worst_case_rows([bc])
    capped = worst_case_rows([bc], shown=3)
    assert full[0][:4] == capped[0][:4] == ["bc", "0/10", "0%", "0/5"]
    assert full[0][4].count(" on a") == 5
    assert capped[0][4] == "HeavyRush on a, Idle on a, LightRush on a and 2 more"
