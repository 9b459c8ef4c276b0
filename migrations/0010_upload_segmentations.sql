-- Migration 0010: an upload from the admin page may carry segmentations beside its montage (a label
-- map or DICOM SEG converted with the study in the admin's browser): their ids, titles and manifests
-- as the Worker checked them, as a JSON array. Their label pages are objects of the upload like the
-- montage's (`labels/<id>/page-NNN.png`); the segmentation rows are made with the dataset.
ALTER TABLE uploads ADD COLUMN segmentations TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(segmentations));
