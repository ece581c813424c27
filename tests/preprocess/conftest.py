import pytest

from gino.types import ImuData


@pytest.fixture(scope="session")
def xsens_imu(shared_data):
    """The raw-count Xsens multi-position record (t, x, y, z counts) as rate ImuData."""
    from gino.io.table import scan_table
    folder = shared_data / "imu_tk_xsens_multipos"
    acc = scan_table(folder / "xsens_acc.mat").values
    gyro = scan_table(folder / "xsens_gyro.mat").values
    return ImuData(acc[:, 0], gyro[:, 1:4], acc[:, 1:4], kind="rate", source="xsens")
