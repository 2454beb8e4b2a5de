"""SpecErrors cross process boundaries (batch and tune episodes run in worker processes)."""

import pickle

from skillspec.io.errors import SpecError, SpecErrors


def test_spec_errors_pickle_round_trip():
    errors = SpecErrors([SpecError("skills/a.yaml", 3, 5, "tree.Sequence[0]", "unknown node 'X'")])
    back = pickle.loads(pickle.dumps(errors))
    assert isinstance(back, SpecErrors) and back.errors == errors.errors and str(back) == str(errors)
