"""FeaturePython proxies.  Saved documents store ``<module>.<class>`` of each proxy, so the
module paths ``freecad.cyclidic_wb.objects.mesh``, ``.net`` and ``.fabrication`` and their class
names are kept stable.  Nothing here imports FreeCADGui."""
