"""MP4 export: Playwright drives the render page frame by frame; jobs run behind a small runner interface."""
