"""A policy as an installed package would provide it (entry-point group escs.policies)."""


class FewestPeople:
    """Choose the option with the fewest people at risk (then the smallest angle)."""

    name = "fewest-people"

    def __call__(self, options):
        """Choose."""
        return min(
            range(len(options)), key=lambda i: (options[i].people, abs(options[i].steering_angle))
        )
