"""Scoring: error against the demonstrated or intended angles beside reactive control, on held-out
sessions, later days and deployment trials, and the reports and plots of it."""
