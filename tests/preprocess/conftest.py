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


@pytest.fixture(scope="session")
def drive_0708(shared_data):
    """rtklibexplorer drive_0708: IMU (sensor frame, z up, SI) and the receiver's RTK solution,
    both in GPS seconds of week."""
    import numpy as np

    from gino.io.gpstime import gps_seconds_from_unix, week_seconds
    from gino.io.rtklib import read_pos
    from gino.io.table import scan_table
    folder = shared_data / "rtklibexplorer_gnss_imu" / "drive_0708"
    v = scan_table(folder / "DERIVED_imu_1934_gpst_si.csv").values
    t, _ = week_seconds(gps_seconds_from_unix(v[:, 0], utc=False))
    keep = np.concatenate(([True], np.diff(t) > 0))
    imu = ImuData(t[keep], v[keep, 4:7], v[keep, 1:4], kind="rate", source="imu_1934")
    return imu, read_pos(folder / "gnss_1934_sf.pos")
