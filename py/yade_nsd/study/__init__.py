# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The benchmark and study harness behind scripts/study and scripts/measure: scenes, protocols, reports."""
