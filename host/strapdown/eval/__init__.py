"""Evaluation of attitude estimators against reference data (BROAD)."""
