import pytest

from weldplace.robot.model import load_robot


@pytest.fixture(scope="session")
def robot():
    return load_robot("fsw-heavy")
