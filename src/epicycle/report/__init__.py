"""Diagnosis reports: figures (PNG) and a self-contained HTML page."""

from epicycle.report.html import ReportExistsError, report_files, write_report

__all__ = ["ReportExistsError", "report_files", "write_report"]
