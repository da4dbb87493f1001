"""The one place where edge units (kPa, MPa, GPa, mm, hours) are converted to SI."""
KPA = 1.0e3
MPA = 1.0e6
GPA = 1.0e9
MM = 1.0e-3
CM = 1.0e-2
HOUR = 3600.0

def kpa(x):
    return x * KPA

def mpa(x):
    return x * MPA

def mm(x):
    return x * MM

def hours(x):
    return x * HOUR
