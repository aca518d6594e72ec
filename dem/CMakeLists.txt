# dem/ (filled by the DEM issue)
