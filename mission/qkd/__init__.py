"""BBM92 for a CW SPDC source: counts, QBER, asymptotic and finite-size key (pure functions, numpy only)."""
