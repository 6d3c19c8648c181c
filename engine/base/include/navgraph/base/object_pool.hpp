#pragma once

// A pool of reusable objects for the calls of a parallel node: the algorithm objects keep
// buffers between calls and must not be shared by concurrent ones, so each call borrows
// one, and a stream allocates one per worker thread, once, instead of one per message.

#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace navgraph::base {

template <class T>
class ObjectPool {
 public:
  // The borrowed object; back in the pool when the lease ends, also by an exception.
  class Lease {
   public:
    Lease(ObjectPool* pool, std::unique_ptr<T> object) : pool_(pool), object_(std::move(object)) {}
    Lease(Lease&&) noexcept = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease() {
      if (object_) pool_->Return(std::move(object_));
    }
    T& operator*() const { return *object_; }
    T* operator->() const { return object_.get(); }

   private:
    ObjectPool* pool_;
    std::unique_ptr<T> object_;
  };

  // A free object, else make() (which returns a std::unique_ptr<T>). Thread-safe.
  template <class Make>
  Lease Borrow(Make make) {
    {
      std::lock_guard lock(mu_);
      if (!free_.empty()) {
        auto object = std::move(free_.back());
        free_.pop_back();
        return Lease(this, std::move(object));
      }
    }
    return Lease(this, make());
  }

 private:
  void Return(std::unique_ptr<T> object) {
    std::lock_guard lock(mu_);
    free_.push_back(std::move(object));
  }

  std::mutex mu_;
  std::vector<std::unique_ptr<T>> free_;
};

}  // namespace navgraph::base
