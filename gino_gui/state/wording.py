"""The core's messages in the GUI's words: run-file keys become the labels and tabs where the
user sets them (the command line keeps the run-file syntax, which is what its users edit)."""

from __future__ import annotations

import re

#: Whole messages that have a better sentence in the GUI (regex on the message).
SENTENCES = (
    (r"imu: missing \(required\).*", "Choose the IMU file on the Data tab."),
    (r"imu\.file: missing \(required\).*", "Choose the IMU file on the Data tab."),
    (r"gnss: missing \(required\).*",
     "Add at least one GNSS antenna file on the Data tab."),
    (r"imu\.format: (\S+) is not a KF-GINS or IMR file.*",
     r"\1 is a text file: describe its columns and units (Data › Columns and units…)."),
)
#: Run-file names inside messages -> where the user sets them.
WORDS = (
    (r"the \[imu\] units \(gyro deg/s or rad/s\), kind, frame and\s+sensor_to_body_rpy_deg",
     "the IMU units (Data › Columns and units…), sensor axes and mounting"),
    (r"the \[\[gnss\]\] lever_arm_m", "the lever arms (Data tab)"),
    (r"\[imu\] time_offset_s", "the IMU time offset (Data tab)"),
    (r"\[imu\] frame", "the sensor axes (Data tab)"),
    (r"\[imu\] grade", "the IMU grade (Data tab)"),
    (r"with \[alignment\] back_to_start = true",
     "with “Carry the attitude back to the first IMU epoch” (Alignment tab)"),
    (r"\[imu\.csv\]", "the IMU columns and units"),
    (r"\[gnss\.csv\]", "the GNSS columns and units"),
    (r"imu\.csv\.time_tag_file", "the time-tag file (Data › Columns and units…)"),
    (r"imu\.csv\.(\w+)", r"the IMU columns and units (\1)"),
    (r"gnss\[(\d)\]\.csv\.(\w+)", r"the columns and units of antenna \1 (\2)"),
    (r"gnss\[(\d)\]\.lever_arm_m", r"the lever arm of antenna \1 (Data tab)"),
    (r"gnss\[(\d)\]\.sd_m", r"σ N, E, D of antenna \1 (Data tab)"),
    (r"gnss\[(\d)\]\.(\w+)", r"antenna \1 (\2)"),
    (r"imu\.sensor_to_body_rpy_deg|sensor_to_body_rpy_deg", "the IMU mounting (Data tab)"),
    (r"imu\.time_offset_s|time_offset_s", "the IMU time offset (Data tab)"),
    (r"imu\.grade", "the IMU grade"),
    (r"imu\.kind", "the IMU data kind"),
    (r"reference\.format", "the reference format (Data tab)"),
    (r"processing\.engine", "the engine (Integration tab)"),
    (r"processing\.(start_s|end_s)", "the processing window (Integration tab)"),
    (r"output\.dir", "the output folder (Export tab)"),
    (r"alignment\.(start_s|end_s)", "the alignment window (Alignment tab)"),
)


def gui_words(message: str) -> str:
    """``message`` with the run file's syntax replaced by the GUI's labels.  A leading
    ``RUN.toml:`` (the run being edited) is dropped: the user is not editing a file."""
    text = " ".join(message.split())
    text = re.sub(r"^\S+\.toml: ", "", text)
    for pattern, sentence in SENTENCES:
        if re.fullmatch(pattern, text):
            return re.sub(pattern, sentence, text)
    return gui_terms(text)


def gui_terms(text: str) -> str:
    """``text`` (a report, laid out in columns) with only the run-file names replaced."""
    for pattern, words in WORDS:
        text = re.sub(pattern, words, text)
    return text
