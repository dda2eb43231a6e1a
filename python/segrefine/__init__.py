"""segrefine's Python tools beside the native module `_segrefine`: `segrefine.batch` refines whole datasets listed
in a manifest on a Dask cluster (a LocalCluster by default)."""
