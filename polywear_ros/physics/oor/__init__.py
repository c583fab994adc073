"""OOR signal processing: profiles, spectra, ISO 3095 (seed chapter 5 definitions)."""
