"""The data contract of the simulator and the recognizer.

One recording (:class:`~jsl.core.recording.Recording`: depth in mm, user mask, the 20
Kinect v1 joints in metres with tracking states, intrinsics) is one ``.npz`` file; a
dataset (:class:`~jsl.core.dataset.Dataset`) is a folder of them with a
``manifest.json``. :mod:`jsl.core.atomic` writes every file through a temporary name;
:mod:`jsl.core.readers` turns real Kinect recordings into the same format. Nothing here
imports :mod:`jsl.sim` or :mod:`jsl.recognizer`.
"""

from .dataset import Dataset, DatasetError
from .recording import JOINTS, Intrinsics, Recording, RecordingError, load_recording

__all__ = ["Recording", "load_recording", "Intrinsics", "JOINTS", "RecordingError",
           "Dataset", "DatasetError"]
