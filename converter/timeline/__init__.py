"""Timeline planning: typed MMS rows + nominal clip lengths -> where and how fast each row plays."""
