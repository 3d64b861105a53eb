// The MMS format as data: mms-schema.json is generated from converter/mms by scripts/mms_schema.py
// (a test keeps it current; the server answers the same at GET /api/schema). Never edit it by hand:
// the web keeps no copy of a column name, alias, group, bound, mode, camera or caption rule.
import SCHEMA from './mms-schema.json' with { type: 'json' };

export default SCHEMA;
export const NONMANUAL_SCHEMA = SCHEMA.nonmanual;
