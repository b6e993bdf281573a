//! The one rule by which every backend keeps and frees its GPU copies.
//!
//! A backend uploads a [`Buffer`] the first time it is drawn and loads a
//! texture the first time a material names it. [`GpuCache`] keeps those
//! copies and frees them when nothing alive uses them any more:
//!
//! - a buffer's copy goes on the first [`GpuCache::collect_garbage`] after the
//!   buffer is dropped (the cache holds only a `Weak` of its
//!   [`Buffer::liveness`], so a streamed buffer's owner can still reach it
//!   with `Arc::get_mut`);
//! - a streamed buffer's copy is rewritten when its [`Buffer::generation`]
//!   moves on;
//! - a texture goes in the same collection once no buffer still held has been
//!   drawn with it. (A buffer shared by meshes under different materials keeps
//!   each texture it was drawn with.)
//!
//! Collections free textures only when buffers went, so a steady frame costs a
//! scan of the buffers and allocates nothing.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::path::PathBuf;
use std::sync::{Arc, Weak};

use crate::geometry::{Buffer, BufferId};
use crate::texture::ImageRef;

/// One uploaded buffer.
#[derive(Debug)]
struct CachedBuffer<B> {
    source: Weak<()>,
    /// The buffer's generation the copy holds.
    generation: u64,
    gpu: B,
    /// The textures it has been drawn with (one, nearly always).
    textures: Vec<TextureKey>,
}

/// Hashes a [`BufferId`] (a number no other buffer has) with one multiply:
/// the lookup every draw makes costs a few nanoseconds instead of SipHash's
/// tens. (Ids are not chosen by anyone hostile, so no flooding to fear.)
#[derive(Debug, Default, Clone, Copy)]
struct IdHasher(u64);

impl std::hash::Hasher for IdHasher {
    fn finish(&self) -> u64 {
        // Fibonacci hashing: spreads consecutive ids over the high bits too.
        self.0.wrapping_mul(0x9E37_79B9_7F4A_7C15)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = self.0.rotate_left(8) ^ u64::from(b);
        }
    }
    fn write_u64(&mut self, id: u64) {
        self.0 = id;
    }
}

type IdMap<V> = HashMap<BufferId, V, std::hash::BuildHasherDefault<IdHasher>>;

/// A texture as a buffer's record of what it was drawn with keeps it.
#[derive(Debug, Clone, PartialEq, Eq)]
enum TextureKey {
    File(PathBuf),
    Pixels(u64),
}

impl TextureKey {
    fn is(&self, image: ImageRef<'_>) -> bool {
        match (self, image) {
            (Self::File(a), ImageRef::File(b)) => a == b,
            (Self::Pixels(a), ImageRef::Pixels(b)) => *a == b.id(),
            _ => false,
        }
    }
    fn of(image: ImageRef<'_>) -> Self {
        match image {
            ImageRef::File(path) => Self::File(path.to_path_buf()),
            ImageRef::Pixels(p) => Self::Pixels(p.id()),
        }
    }
}

/// A backend's GPU copies: buffers of type `B` by [`BufferId`], textures of
/// type `T` by path (a file's) or id (pixels in memory).
#[derive(Debug)]
pub struct GpuCache<B, T> {
    buffers: IdMap<CachedBuffer<B>>,
    files: HashMap<PathBuf, T>,
    pixels: HashMap<u64, T>,
}

impl<B, T> Default for GpuCache<B, T> {
    fn default() -> Self {
        Self {
            buffers: IdMap::default(),
            files: HashMap::new(),
            pixels: HashMap::new(),
        }
    }
}

impl<B, T> GpuCache<B, T> {
    /// The copy of `buffer`, made by `upload` on first sight, drawn with
    /// `texture`: the texture is kept while the buffer lives. Allocates only
    /// on an upload or the first time the buffer is drawn with a texture.
    /// (A streamed buffer's copy is rewritten with [`GpuCache::streamed`].)
    pub fn buffer<E>(
        &mut self,
        buffer: &Arc<Buffer>,
        texture: Option<ImageRef<'_>>,
        upload: impl FnOnce(&Buffer) -> Result<B, E>,
    ) -> Result<&B, E> {
        self.streamed(buffer, texture, upload, |_, _| Ok(()))
    }

    /// [`GpuCache::buffer`], and when the buffer has been rewritten since its
    /// copy was made, `rewrite` brings the copy up to date.
    pub fn streamed<E>(
        &mut self,
        buffer: &Buffer,
        texture: Option<ImageRef<'_>>,
        upload: impl FnOnce(&Buffer) -> Result<B, E>,
        rewrite: impl FnOnce(&mut B, &Buffer) -> Result<(), E>,
    ) -> Result<&B, E> {
        let cached = match self.buffers.entry(buffer.id()) {
            Entry::Occupied(e) => {
                let cached = e.into_mut();
                if cached.generation != buffer.generation() {
                    rewrite(&mut cached.gpu, buffer)?;
                    cached.generation = buffer.generation();
                }
                cached
            }
            Entry::Vacant(e) => e.insert(CachedBuffer {
                source: buffer.liveness(),
                generation: buffer.generation(),
                gpu: upload(buffer)?,
                textures: Vec::new(),
            }),
        };
        if let Some(texture) = texture
            && !cached.textures.iter().any(|t| t.is(texture))
        {
            cached.textures.push(TextureKey::of(texture));
        }
        Ok(&cached.gpu)
    }

    /// The texture of `image`, made by `load` on first sight.
    pub fn texture<'i>(&mut self, image: ImageRef<'i>, load: impl FnOnce(ImageRef<'i>) -> T) -> &T {
        match image {
            ImageRef::File(path) => {
                if !self.files.contains_key(path) {
                    let t = load(image);
                    self.files.insert(path.to_path_buf(), t);
                }
                // Present: inserted just above if it was not.
                &self.files[path]
            }
            ImageRef::Pixels(p) => self.pixels.entry(p.id()).or_insert_with(|| load(image)),
        }
    }

    /// The texture of `image`, if held.
    pub fn get_texture(&self, image: ImageRef<'_>) -> Option<&T> {
        match image {
            ImageRef::File(path) => self.files.get(path),
            ImageRef::Pixels(p) => self.pixels.get(&p.id()),
        }
    }

    /// Frees the copies of buffers whose [`Buffer`] is gone and, if any went,
    /// the textures no remaining buffer has been drawn with. Returns how many
    /// buffers and textures were freed.
    pub fn collect_garbage(&mut self) -> (usize, usize) {
        let buffers = self.buffers.len();
        self.buffers.retain(|_, b| b.source.strong_count() > 0);
        let freed_buffers = buffers - self.buffers.len();
        if freed_buffers == 0 {
            return (0, 0);
        }
        let textures = self.texture_count();
        let held = &self.buffers;
        self.files.retain(|path, _| {
            held.values().any(|b| {
                b.textures
                    .iter()
                    .any(|t| matches!(t, TextureKey::File(f) if f == path))
            })
        });
        self.pixels.retain(|id, _| {
            held.values()
                .any(|b| b.textures.contains(&TextureKey::Pixels(*id)))
        });
        (freed_buffers, textures - self.texture_count())
    }

    /// Number of buffers held.
    pub fn buffer_count(&self) -> usize {
        self.buffers.len()
    }

    /// Number of textures held.
    pub fn texture_count(&self) -> usize {
        self.files.len() + self.pixels.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vertex;
    use std::path::Path;

    fn buffer() -> Arc<Buffer> {
        Arc::new(Buffer::new(vec![Vertex::default(); 3], vec![0, 1, 2]).expect("a triangle"))
    }

    #[test]
    fn copies_live_as_long_as_what_uses_them() {
        let mut cache: GpuCache<u32, &'static str> = GpuCache::default();
        let (a, b) = (buffer(), buffer());
        let brick = ImageRef::File(Path::new("brick.png"));
        for (buf, n) in [(&a, 1), (&b, 2)] {
            cache.texture(brick, |_| "brick");
            assert_eq!(
                *cache.buffer(buf, Some(brick), |_| Ok::<_, ()>(n)).unwrap(),
                n
            );
        }
        // Second sight: no upload.
        assert_eq!(*cache.buffer(&a, Some(brick), |_| Err(())).unwrap(), 1);
        assert_eq!(cache.collect_garbage(), (0, 0));

        drop(a);
        assert_eq!(cache.collect_garbage(), (1, 0), "b still uses the brick");
        assert!(cache.get_texture(brick).is_some());
        assert_eq!(*cache.buffer(&b, None, |_| Err(())).unwrap(), 2);
        drop(b);
        assert_eq!(cache.collect_garbage(), (1, 1));
        assert_eq!((cache.buffer_count(), cache.texture_count()), (0, 0));
    }

    #[test]
    fn a_shared_buffer_keeps_every_texture_it_is_drawn_with() {
        let mut cache: GpuCache<u32, &'static str> = GpuCache::default();
        let (shared, other) = (buffer(), buffer());
        let pixels = crate::texture::Pixels::from_top_down("mem", image::RgbaImage::new(1, 1))
            .expect("one pixel");
        let (brick, wood) = (
            ImageRef::File(Path::new("brick.png")),
            ImageRef::Pixels(&pixels),
        );
        // Two meshes share a buffer under two materials, each frame.
        for _ in 0..3 {
            for t in [brick, wood] {
                cache.texture(t, |_| "loaded");
                cache.buffer(&shared, Some(t), |_| Ok::<_, ()>(1)).unwrap();
            }
        }
        cache.buffer(&other, None, |_| Ok::<_, ()>(2)).unwrap();
        drop(other);
        assert_eq!(cache.collect_garbage(), (1, 0), "both still drawn");
        assert!(cache.get_texture(brick).is_some() && cache.get_texture(wood).is_some());
        drop(shared);
        assert_eq!(cache.collect_garbage(), (1, 2));
    }

    #[test]
    fn a_rewritten_buffer_is_rewritten_in_its_copy_not_uploaded_again() {
        let mut cache: GpuCache<Vec<u32>, ()> = GpuCache::default();
        let mut a = buffer();
        let copy = |b: &Buffer| b.indices().to_vec();
        let rewrite = |gpu: &mut Vec<u32>, b: &Buffer| {
            gpu.clear();
            gpu.extend_from_slice(b.indices());
            Ok::<_, ()>(())
        };
        cache.streamed(&a, None, |b| Ok(copy(b)), rewrite).unwrap();
        // The owner reaches its buffer though the cache watches it.
        let b = Arc::get_mut(&mut a).expect("the cache holds no Arc of the buffer");
        b.rewrite(&[Vertex::default(); 4], &[0, 1, 2, 1, 2, 3])
            .unwrap();
        assert_eq!(b.generation(), 1);
        assert!(b.rewrite(&[Vertex::default(); 2], &[0, 1, 2]).is_err());
        assert_eq!(a.indices().len(), 6, "a refused rewrite changes nothing");
        let gpu = cache
            .streamed(&a, None, |_| Err(()), rewrite)
            .expect("rewritten, not uploaded");
        assert_eq!(gpu, &[0, 1, 2, 1, 2, 3]);
        // Same generation: nothing to do.
        cache
            .streamed(&a, None, |_| Err(()), |_, _| Err(()))
            .unwrap();
        assert_eq!(cache.buffer_count(), 1);
        drop(a);
        assert_eq!(cache.collect_garbage(), (1, 0));
    }

    #[test]
    fn a_failed_upload_is_not_kept() {
        let mut cache: GpuCache<u32, ()> = GpuCache::default();
        let a = buffer();
        assert!(cache.buffer(&a, None, |_| Err("too large")).is_err());
        assert_eq!(cache.buffer_count(), 0);
        assert_eq!(*cache.buffer(&a, None, |_| Ok::<_, ()>(7)).unwrap(), 7);
    }
}
