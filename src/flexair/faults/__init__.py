"""Reliability tooling: allocation fuzzing and fault injection in simulated flight (issue 10).

``alloc_fuzz`` throws hostile inputs at every allocation back-end and counts contract
violations; ``schedule``/``plant`` describe and apply faults in flight; ``flight`` flies a
schedule and ``table`` turns the outcomes into a report section.
"""
