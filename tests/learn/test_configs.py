import pytest

from beclone.learn.configs import BCConfig, bc_settings_problem


def test_bc_defaults_pass_the_check():
    assert bc_settings_problem({}) is None
    assert bc_settings_problem({"epochs": 15, "patience": 3, "type_balance": 0.5}) is None


@pytest.mark.parametrize(
    "values, problem",
    [
        ({"epochs": 0}, "field 'epochs' is 0, expected a positive integer"),
        ({"batch_size": 2.5}, "field 'batch_size' is 2.5, expected a positive integer"),
        ({"val_fraction": 1.0}, "field 'val_fraction' is 1.0, expected a number in [0, 1)"),
        ({"type_balance": -1}, "field 'type_balance' is -1, expected a number >= 0"),
        ({"type_balance": True}, "field 'type_balance' is True, expected a number >= 0"),
        ({"type_balance": "0.5"}, "field 'type_balance' is '0.5', expected a number >= 0"),
    ],
)
def test_bad_bc_settings_name_the_field(values, problem):
    assert bc_settings_problem(values) == problem


def test_the_check_reads_a_config_as_well_as_a_plan_table():
    from dataclasses import asdict

    assert bc_settings_problem(asdict(BCConfig(type_balance=0.5))) is None
    assert "type_balance" in bc_settings_problem(asdict(BCConfig(type_balance=-0.1)))
