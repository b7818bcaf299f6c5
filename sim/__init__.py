"""Simulated environments, controllers, demonstrators and experiments for :mod:`asm`.

``sim`` depends on :mod:`asm`; :mod:`asm` never imports ``sim``.
"""
