import pytest


@pytest.fixture(scope="session")
def xsens_imu(shared_data):
    """The raw-count Xsens multi-position record (t, x, y, z counts) as rate ImuData."""
    from gino.io.text import read_imu_csv
    folder = shared_data / "imu_tk_xsens_multipos"
    return read_imu_csv(folder / "xsens_acc.mat",
                        {"columns": ["time", "ax", "ay", "az"],
                         "gyro_file": str(folder / "xsens_gyro.mat"),
                         "gyro_columns": ["time", "gx", "gy", "gz"],
                         "accel_unit": "counts", "gyro_unit": "counts"}, kind="rate")


@pytest.fixture(scope="session")
def drive_0708(shared_data):
    """rtklibexplorer drive_0708 through the GINO readers: the IMU as recorded (sensor frame,
    z up, SI) and the receiver's RTK solution, both in GPS seconds of week."""
    from gino.io import read_gnss, read_imu
    from gino.runfile import parse_run
    folder = shared_data / "rtklibexplorer_gnss_imu" / "drive_0708"
    run = parse_run({"imu": {"file": "DERIVED_imu_1934_gpst_si.csv", "format": "csv",
                             "csv": {"columns": ["time", "ax", "ay", "az", "gx", "gy", "gz"],
                                     "time_format": "unix-gpst"}},
                     "gnss": [{"file": "gnss_1934_sf.pos", "format": "rtklib-pos"}]},
                    folder / "run.toml")
    return read_imu(run), read_gnss(run)[0]
