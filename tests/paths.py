"""Where the tests find the repository's files, from any folder of tests/."""

from pathlib import Path

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
PACKAGE = ROOT / "feasplan"
PROBLEMS = ROOT / "problems"
EXAMPLES = ROOT / "examples"
DATA = TESTS / "data"
ROBOT_DATA = PACKAGE / "robots" / "data"  # the URDFs feasplan ships (panda, iiwa14)
