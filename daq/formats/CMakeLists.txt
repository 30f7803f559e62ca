# Importers: one file pair per format; each adds itself here.
