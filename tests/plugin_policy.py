"""A policy as an installed package would provide it (entry-point group escs.policies)."""


class FewestPeople:
    """Choose the option with the fewest people at risk (then the smallest angle)."""

    name = "fewest-people"

    def __call__(self, options):
        """Choose."""
        return min(
            range(len(options)), key=lambda i: (options[i].people, abs(options[i].steering_angle))
        )


class FewestPeopleVectorised(FewestPeople):
    """The same, with the vectorised form that sweeps need."""

    name = "fewest-people-vectorised"

    def steers(self, cost_stay, people_stay, cost_steer, people_steer, steering_angle):
        """Steer where the evasive path holds fewer people."""
        import numpy as np

        return (np.asarray(people_steer) < np.asarray(people_stay)).astype(np.int8)
