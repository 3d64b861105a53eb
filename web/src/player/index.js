// Public surface of the player core.
export { MmsPlayer, MIN_RATE, MAX_RATE } from './player.js';
export { MmsApi, ApiError } from './api.js';
export { CAMERA_PRESETS, cameraLabel } from './cameras.js';
export { readAnimationGlb } from './animation.js';
export { rowsAt, crossings, isMainRow } from './rows.js';
export { avatarRig, loadAvatarGltf } from './avatar.js';
