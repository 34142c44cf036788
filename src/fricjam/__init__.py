"""fricjam: static packings of frictional disks (GA and Cundall-Strack models) at jamming onset."""

__version__ = "0.1.0"
