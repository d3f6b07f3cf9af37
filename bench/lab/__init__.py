"""The laboratory a station belongs to: its identity, accreditation, the table's certificate, its decision rule."""

from bench.lab.certificate import certificate_warning
from bench.lab.lab import Accreditation, Lab, TableCertificate, lab_of, load_lab

__all__ = ["Accreditation", "Lab", "TableCertificate", "certificate_warning", "lab_of", "load_lab"]
