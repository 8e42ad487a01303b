"""The report: ``railvib report [VEHICLE] -o DIR`` (index.html, figures, NetCDF)."""
