"""Plants of their own, one file each: every module here is imported when a plant or a task is looked up
that is not registered yet (:func:`somrl.tasks.plant.discover_plants`), and registers itself
(:func:`somrl.tasks.plant.register_plant`). Add a plant by adding its file; nothing else changes."""
