"""Symbolic derivation of the TLP model (build step): SymPy and CasADi, code generation, report.

Never imported by the tlpgen runtime. It reads ``tlpgen.params`` (plain data) for the presets.
"""
