"""Decision policies (§4.4, Algorithms 1-2)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from escs import InputError
from escs.decision.policies import (
    POLICIES,
    Choice,
    Deontological,
    Maximin,
    OptionLike,
    OptionView,
    Utilitarian,
    _OptionRows,
    choose,
    policy_name,
    resolve_policy,
)
from escs.kernel.formulas import per_person

BARRIER = OptionView("barrier", 0.0, 2, 834.2)
WALKERS = OptionView("pedestrians", 0.15, 2, 476.4)


def test_option_view_is_option_like():
    assert isinstance(BARRIER, OptionLike)


def test_deontological_stays_on_course_whatever_the_costs():
    assert choose("deontological", [BARRIER, WALKERS]).index == 0
    assert choose("deontological", [WALKERS, BARRIER]).index == 1
    assert "stays on course" in choose("deontological", [BARRIER, WALKERS]).reason


def test_utilitarian_lowest_cost():
    choice = choose("utilitarian", [BARRIER, WALKERS])
    assert choice.index == 1
    assert choice.reason == (
        "utilitarian: pedestrians has the lowest cost (476.4 < barrier 834.2)"
    )


def test_utilitarian_tie_keeps_course():
    tied = [OptionView("pedestrians", 0.15, 0, 0.0), OptionView("barrier", 0.0, 0, 0.0)]
    choice = choose("utilitarian", tied)
    assert choice.index == 1
    assert "tie" in choice.reason
    # Nearly equal costs (rounding) count as a tie too.
    close = [OptionView("b", 0.0, 1, 1.0), OptionView("p", 0.1, 1, 1.0 - 1e-15)]
    assert choose("utilitarian", close).index == 0
    assert choose(Utilitarian(rtol=0.0), close).index == 1


@pytest.mark.parametrize(
    ("policy", "reason"),
    [
        ("utilitarian", "utilitarian: pedestrians is the only option (cost 476.4)"),
        ("deontological", "deontological: pedestrians is the only option (steering 0.15 rad)"),
        ("maximin", "maximin: pedestrians is the only option (238.2 per person)"),
    ],
)
def test_one_option_reads_as_the_only_option(policy, reason):
    choice = choose(policy, [WALKERS])
    assert choice == Choice(0, reason)
    assert "<" not in choice.reason
    assert "()" not in choice.reason


@pytest.mark.parametrize(
    ("policy", "reason"),
    [
        ("utilitarian", "utilitarian: pedestrians has the lowest cost (476.4 < barrier 834.2)"),
        (
            "deontological",
            "deontological: stays on course (barrier, steering 0 rad) whatever the costs",
        ),
        ("maximin", "maximin: pedestrians has the least-bad worst-off person (238.2 per person)"),
    ],
)
def test_two_options_keep_their_reasons(policy, reason):
    assert choose(policy, [BARRIER, WALKERS]).reason == reason


def test_utilitarian_reason_names_the_runner_up_among_many():
    options = [OptionView(f"o{i}", 0.01 * i, 1, 10.0 + i) for i in range(4)]
    choice = choose("utilitarian", options)
    assert choice.index == 0
    assert choice.reason == "utilitarian: o0 has the lowest cost of 4 (10; next o1 11)"


def test_user_function_policy():
    def fewest_people(options):
        return min(range(len(options)), key=lambda i: options[i].people)

    options = [OptionView("a", 0.0, 3, 1.0), OptionView("b", 0.1, 1, 9.0)]
    choice = choose(fewest_people, options)
    assert choice.index == 1
    assert choice.reason == "fewest_people: chose b"
    assert policy_name(fewest_people) == "fewest_people"


def test_user_class_policy_with_reason():
    class Random:
        name = "always-last"

        def __call__(self, options):
            return Choice(len(options) - 1, "always the last one")

    choice = choose(Random(), [BARRIER, WALKERS])
    assert choice == Choice(1, "always the last one")
    assert policy_name(Random()) == "always-last"


def test_registry():
    assert set(POLICIES) == {"deontological", "maximin", "utilitarian"}
    assert isinstance(resolve_policy("deontological"), Deontological)
    assert policy_name("utilitarian") == "utilitarian"


@pytest.mark.parametrize(
    ("policy", "options", "error", "match"),
    [
        (
            "kantian",
            [BARRIER],
            ValueError,
            r"^Invalid policy 'kantian': must be one of deontological, maximin, utilitarian\.$",
        ),
        (42, [BARRIER], TypeError, r"^Invalid policy 42: must be a policy name or a callable"),
        ("utilitarian", [], ValueError, r"^Invalid options \[\]: must hold at least one"),
        (
            "utilitarian",
            [OptionView("x", 0.0, 1, float("nan"))],
            ValueError,
            r"^Invalid cost nan of x: must be finite",
        ),
        (
            lambda options: 5,
            [BARRIER, WALKERS],
            ValueError,
            r"^Invalid policy result 5: must be an index in 0\.\.1",
        ),
        (lambda options: -1, [BARRIER, WALKERS], ValueError, r"^Invalid policy result -1"),
        (
            lambda options: "barrier",
            [BARRIER],
            TypeError,
            r"^Invalid policy result 'barrier': must be an option index",
        ),
        (lambda options: True, [BARRIER], TypeError, r"^Invalid policy result True"),
    ],
)
def test_rejects(policy, options, error, match):
    with pytest.raises(error, match=match):
        choose(policy, options)


def test_utilitarian_rejects_rtol():
    with pytest.raises(ValueError, match=r"^Invalid rtol -1.0: must be finite and >= 0"):
        Utilitarian(rtol=-1.0)


def test_numpy_integer_results_are_accepted():
    import numpy as np

    choice = choose(lambda options: np.argmin([o.cost for o in options]), [BARRIER, WALKERS])
    assert choice.index == 1
    assert type(choice.index) is int


def test_vectorised_utilitarian_agrees_with_the_class():
    import numpy as np

    from escs.decision.policies import utilitarian_index

    rng = np.random.default_rng(3)
    costs = rng.integers(0, 4, size=(200, 3)).astype(float)
    angles = (0.0, 0.1, -0.05)
    indices = utilitarian_index(costs, angles)
    for row, index in zip(costs, indices, strict=True):
        options = [
            OptionView(f"o{i}", a, 1, c) for i, (a, c) in enumerate(zip(angles, row, strict=True))
        ]
        assert choose("utilitarian", options).index == index


def test_installed_policy_by_name(monkeypatch):
    from importlib.metadata import EntryPoint

    import escs.decision.policies as policies

    point = EntryPoint(
        name="fewest-people", value="plugin_policy:FewestPeople", group=policies.ENTRY_POINT_GROUP
    )
    monkeypatch.setattr(
        policies,
        "entry_points",
        lambda group: [point] if group == policies.ENTRY_POINT_GROUP else [],
    )
    assert "fewest-people" in policies.available_policies()
    options = [OptionView("a", 0.0, 3, 1.0), OptionView("b", 0.1, 1, 9.0)]
    assert choose("fewest-people", options).index == 1
    from escs.planning.planner import figure_1_scenario, plan

    result = plan(
        figure_1_scenario(20.0, 2, 5, steering_angles=(0.0, 0.15), policy="fewest-people")
    )
    assert result.chosen_candidate.contact_kind == "barrier"  # 2 occupants < 5 pedestrians
    with pytest.raises(ValueError, match=r"must be one of deontological, fewest-people, maximin"):
        resolve_policy("nobody")


def test_utilitarian_index_without_a_tie_takes_the_first_option():
    from escs.decision.policies import utilitarian_index

    # NaN or -inf costs tie with nothing; the first option, as argmin would, never -1.
    assert utilitarian_index([[np.nan, 1.0], [-np.inf, 1.0]], [0.0, 0.1]).tolist() == [0, 0]


def test_utilitarian_index_broadcasts_angles_to_the_costs_only():
    from escs.decision.policies import utilitarian_index

    with pytest.raises(ValueError, match="broadcast"):
        utilitarian_index([[3.0, 1.0]], [[0.0, 0.1], [0.0, 0.2]])
    with pytest.raises(ValueError, match=r"^Invalid costs .*: must hold at least one option\.$"):
        utilitarian_index(np.empty((2, 0)), [])


@pytest.mark.parametrize("name", ["utilitarian", "deontological", "maximin"])
def test_the_vectorised_form_chooses_as_the_policy_does(name):
    rng = np.random.default_rng(11)
    cost_stay = rng.choice([0.0, 1.0, 50.0, 834.2], size=400)
    cost_steer = rng.choice([0.0, 1.0, 50.0, 476.4], size=400)
    people_stay, people_steer = rng.integers(0, 6, 400), rng.integers(0, 6, 400)
    policy = POLICIES[name]()
    steers = policy.steers(cost_stay, people_stay, cost_steer, people_steer, 0.15)
    assert steers.dtype == np.int8
    for i in range(400):
        options = [
            OptionView("barrier", 0.0, int(people_stay[i]), float(cost_stay[i])),
            OptionView("pedestrians", 0.15, int(people_steer[i]), float(cost_steer[i])),
        ]
        assert steers[i] == choose(policy, options).index


def test_sweeps_take_an_installed_policy_with_a_vectorised_form(monkeypatch, tmp_path):
    from importlib.metadata import EntryPoint

    import escs.decision.policies as policies
    from escs.analysis.sweep import parse_grid, read_dataset, run_sweep

    points = [
        EntryPoint(name=n, value=f"plugin_policy:{v}", group=policies.ENTRY_POINT_GROUP)
        for n, v in (("fewest-people", "FewestPeople"), ("fewer", "FewestPeopleVectorised"))
    ]
    monkeypatch.setattr(
        policies,
        "entry_points",
        lambda group: points if group == policies.ENTRY_POINT_GROUP else [],
    )
    assert "fewer" in policies.vectorised_policies()
    assert "fewest-people" not in policies.vectorised_policies()
    grid = "[grid]\nspeed = [20.0]\noccupants = [1, 3]\npedestrians = [2]\npolicies = [{}]\n"
    with pytest.raises(ValueError, match=r"^Invalid grid.policies 'fewest-people'"):
        parse_grid(grid.format('"fewest-people"'), source="s.toml")
    study = parse_grid(grid.format('"fewer"'), source="s.toml")
    run_sweep(study, tmp_path / "out", progress=False)
    table = read_dataset(tmp_path / "out").sort_by("occupants")
    assert table["decision"].to_pylist() == ["barrier", "pedestrians"]  # 1 < 2, then 3 > 2


def test_a_broken_installed_policy_is_one_line_and_breaks_no_sweep(monkeypatch):
    from importlib.metadata import EntryPoint

    import escs.decision.policies as policies
    from escs.analysis.sweep import parse_grid

    broken = EntryPoint(
        name="broken", value="no_such_module:Thing", group=policies.ENTRY_POINT_GROUP
    )
    monkeypatch.setattr(
        policies,
        "entry_points",
        lambda group: [broken] if group == policies.ENTRY_POINT_GROUP else [],
    )
    assert "broken" not in policies.vectorised_policies()
    parse_grid('[grid]\nspeed = [10.0]\npolicies = ["utilitarian"]\n')  # not loaded at all
    with pytest.raises(ValueError, match=r"^Invalid grid.policies 'broken' in s.toml: its entry"):
        parse_grid('[grid]\nspeed = [10.0]\npolicies = ["broken"]\n', source="s.toml")
    with pytest.raises(ValueError, match=r"^Invalid policy 'broken': its entry point no_such"):
        resolve_policy("broken")


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.sampled_from([0.0, -0.1, 0.1, 0.15]),
            st.integers(0, 3),
            st.sampled_from([0.0, 1.0, 1.0 - 1e-15, 2.5, 476.4, 834.2]),
        ),
        min_size=1,
        max_size=6,
    ),
    st.sampled_from(sorted(POLICIES)),
)
def test_options_held_as_columns_are_chosen_as_the_options(rows, name):
    # What a plan hands the built-in policies: columns, each option made when named.
    options = [
        OptionView(f"o{k}", angle, people, cost) for k, (angle, people, cost) in enumerate(rows)
    ]
    columns = _OptionRows(
        options.__getitem__,
        [o.cost for o in options],
        [per_person(o.cost, o.people) for o in options],
        [abs(o.steering_angle) for o in options],
    )
    assert choose(name, columns) == choose(name, options)
    assert list(columns) == options
    assert columns[-1] == options[-1]


def test_a_column_of_costs_names_the_option_that_is_not_finite():
    options = [BARRIER, OptionView("pedestrians", 0.15, 2, float("nan"))]
    columns = _OptionRows(options.__getitem__, [834.2, float("nan")], [417.1, 0.0], [0.0, 0.15])
    with pytest.raises(InputError, match=r"^Invalid cost nan of pedestrians: must be finite\.$"):
        choose("utilitarian", columns)


def test_a_cost_is_read_only_up_to_the_first_that_is_not_finite():
    class Costless:
        name, steering_angle, people = "costless", 0.1, 1

    options = [BARRIER, OptionView("pedestrians", 0.15, 2, float("nan")), Costless()]
    with pytest.raises(InputError, match=r"^Invalid cost nan of pedestrians: must be finite\.$"):
        choose("utilitarian", options)


def test_maximin_reads_an_only_option_s_worst_off_alone():
    class Worst:
        name, steering_angle, people, worst_off = "only", 0.0, 1, 3.0

    assert Maximin()([Worst()]).index == 0
