"""From a sweep's runs to a design verdict: tendon fatigue (fatigue), extremes by a named method
(extremes), criteria as data (criteria), and `tlpgen design-check` (check)."""
