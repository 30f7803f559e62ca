# Signal analysis: windows, Welch, RMS, peaks; each file pair adds itself here.
