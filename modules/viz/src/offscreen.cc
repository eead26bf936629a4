#include "mmt/viz/offscreen.h"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkGlyph3D.h>
#include <vtkImageData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkPlaneSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTexture.h>
#include <vtkTriangle.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <cstdlib>
#include <cstring>

#include "grab.h"
#include "mmt/capture/png.h"
#include "mmt/core/error.h"
#include "mmt/core/gl_leak_scope.h"
#include "mmt/viz/display.h"

namespace mmt::viz {

struct OffscreenRenderer::Impl {
  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  int width, height;
};

OffscreenRenderer::OffscreenRenderer(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width < 1 || height < 1) throw Error("OffscreenRenderer: size must be positive");
  impl_->width = width;
  impl_->height = height;
  impl_->window->SetOffScreenRendering(1);
  impl_->window->SetSize(width, height);
  impl_->window->SetMultiSamples(4);
  impl_->window->AddRenderer(impl_->renderer);
}

OffscreenRenderer::~OffscreenRenderer() = default;

namespace {

vtkSmartPointer<vtkActor> LineActor(const LineSet& l) {
  vtkNew<vtkPoints> pts;
  for (const auto& p : l.points) pts->InsertNextPoint(p.x(), p.y(), p.z());
  vtkNew<vtkCellArray> cells;
  for (const auto& [a, b] : l.segments) {
    const vtkIdType ids[2] = {a, b};
    cells->InsertNextCell(2, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetLines(cells);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(l.color.x(), l.color.y(), l.color.z());
  actor->GetProperty()->SetLineWidth(static_cast<float>(l.width_px));
  actor->GetProperty()->SetLighting(false);
  return actor;
}

vtkSmartPointer<vtkActor> SphereActor(const SphereSet& s) {
  vtkNew<vtkPoints> pts;
  for (const auto& p : s.centers) pts->InsertNextPoint(p.x(), p.y(), p.z());
  vtkNew<vtkPolyData> centers;
  centers->SetPoints(pts);
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(s.radius_m);
  sphere->SetThetaResolution(16);
  sphere->SetPhiResolution(12);
  vtkNew<vtkGlyph3D> glyphs;
  glyphs->SetInputData(centers);
  glyphs->SetSourceConnection(sphere->GetOutputPort());
  glyphs->ScalingOff();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(glyphs->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(s.color.x(), s.color.y(), s.color.z());
  return actor;
}

vtkSmartPointer<vtkActor> MeshActor(const MeshSet& m) {
  vtkNew<vtkPoints> pts;
  for (const auto& p : m.vertices) pts->InsertNextPoint(p.x(), p.y(), p.z());
  vtkNew<vtkCellArray> cells;
  for (const auto& f : m.faces) {
    const vtkIdType ids[3] = {f[0], f[1], f[2]};
    cells->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetPolys(cells);
  vtkNew<vtkPolyDataMapper> mapper;
  if (m.colors.size() == m.vertices.size() && !m.colors.empty()) {
    vtkNew<vtkUnsignedCharArray> c;
    c->SetNumberOfComponents(3);
    c->SetName("colors");
    for (const auto& col : m.colors) c->InsertNextTuple3(col[0], col[1], col[2]);
    poly->GetPointData()->SetScalars(c);
    mapper->SetColorModeToDirectScalars();
  } else {
    mapper->ScalarVisibilityOff();
  }
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(m.color.x(), m.color.y(), m.color.z());
  actor->GetProperty()->SetOpacity(m.opacity);
  actor->GetProperty()->SetInterpolationToGouraud();
  return actor;
}

vtkSmartPointer<vtkActor> ImageActor(const ImageQuad& q) {
  vtkNew<vtkPlaneSource> plane;
  // Origin at the bottom-left corner; point1 along the bottom edge, point2 up the left edge, so
  // texture (0, 0) is the image's bottom-left pixel as VTK stores images.
  plane->SetOrigin(q.corners[3].x(), q.corners[3].y(), q.corners[3].z());
  plane->SetPoint1(q.corners[2].x(), q.corners[2].y(), q.corners[2].z());
  plane->SetPoint2(q.corners[0].x(), q.corners[0].y(), q.corners[0].z());
  vtkNew<vtkImageData> img;
  img->SetDimensions(q.width, q.height, 1);
  img->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<unsigned char*>(img->GetScalarPointer());
  const size_t row = static_cast<size_t>(q.width) * 3;
  for (int y = 0; y < q.height; ++y) std::memcpy(dst + y * row, q.rgb.data() + (q.height - 1 - y) * row, row);
  vtkNew<vtkTexture> tex;
  tex->SetInputData(img);
  tex->InterpolateOn();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(plane->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->SetTexture(tex);
  actor->GetProperty()->SetLighting(false);
  return actor;
}

void Populate(vtkRenderer* r, const Scene& scene, const ViewCamera& cam) {
  r->RemoveAllViewProps();
  r->SetBackground(scene.background.x(), scene.background.y(), scene.background.z());
  for (const LineSet& l : scene.lines) r->AddActor(LineActor(l));
  for (const SphereSet& s : scene.spheres) r->AddActor(SphereActor(s));
  for (const MeshSet& m : scene.meshes) r->AddActor(MeshActor(m));
  for (const ImageQuad& q : scene.images) r->AddActor(ImageActor(q));
  for (const TextLabel& t : scene.labels) {
    vtkNew<vtkTextActor> text;
    text->SetInput(t.text.c_str());
    text->SetDisplayPosition(t.x_px, t.y_px);
    text->GetTextProperty()->SetFontSize(t.size_pt);
    text->GetTextProperty()->SetColor(t.color.x(), t.color.y(), t.color.z());
    r->AddActor2D(text);
  }
  vtkCamera* c = r->GetActiveCamera();
  c->SetPosition(cam.eye.x(), cam.eye.y(), cam.eye.z());
  c->SetFocalPoint(cam.target.x(), cam.target.y(), cam.target.z());
  c->SetViewUp(cam.up.x(), cam.up.y(), cam.up.z());
  c->SetViewAngle(cam.view_angle_deg);
  r->ResetCameraClippingRange();
}

}  // namespace

// A window with a trackball interactor showing `scene`.
struct InteractiveWindow {
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkRenderWindowInteractor> interactor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  InteractiveWindow(const Scene& scene, const ViewCamera& camera, int width, int height, const std::string& title) {
    RequireDisplay();
    Populate(renderer, scene, camera);
    window->SetSize(width, height);
    window->SetWindowName(title.c_str());
    window->AddRenderer(renderer);
    interactor->SetInteractorStyle(style);
    interactor->SetRenderWindow(window);
    MMT_GL_ALLOCATIONS_NOT_LEAK_CHECKED();
    window->Render();
  }
};

void ShowInteractive(const Scene& scene, const ViewCamera& camera, int width, int height, const std::string& title) {
  InteractiveWindow iw(scene, camera, width, height, title);
  iw.interactor->Start();
}

void PlayInteractive(const std::function<Scene(int)>& frame, int count, double fps, const ViewCamera& camera, int width, int height,
                     const std::string& title) {
  if (count <= 0) throw Error("play: no frames");
  InteractiveWindow iw(frame(0), camera, width, height, title);
  vtkRenderer* r = iw.renderer;
  vtkRenderWindow* window = iw.window;
  vtkRenderWindowInteractor* interactor = iw.interactor;
  struct State {
    const std::function<Scene(int)>* frame;
    int count, next;
    vtkRenderer* renderer;
    vtkRenderWindow* window;
  } state{&frame, count, 1 % count, r, window};
  vtkNew<vtkCallbackCommand> tick;
  tick->SetClientData(&state);
  tick->SetCallback([](vtkObject*, unsigned long, void* data, void*) {
    auto* s = static_cast<State*>(data);
    // Keep the camera the user has moved: copy it around the repopulation.
    vtkCamera* c = s->renderer->GetActiveCamera();
    double pos[3], focal[3], up[3];
    c->GetPosition(pos);
    c->GetFocalPoint(focal);
    c->GetViewUp(up);
    const double angle = c->GetViewAngle();
    ViewCamera keep;
    keep.eye = Eigen::Vector3d(pos[0], pos[1], pos[2]);
    keep.target = Eigen::Vector3d(focal[0], focal[1], focal[2]);
    keep.up = Eigen::Vector3d(up[0], up[1], up[2]);
    keep.view_angle_deg = angle;
    Populate(s->renderer, (*s->frame)(s->next), keep);
    s->next = (s->next + 1) % s->count;
    MMT_GL_ALLOCATIONS_NOT_LEAK_CHECKED();
    s->window->Render();
  });
  interactor->AddObserver(vtkCommand::TimerEvent, tick);
  interactor->Initialize();
  interactor->CreateRepeatingTimer(static_cast<unsigned long>(1000.0 / std::max(1.0, fps)));
  interactor->Start();
}

RgbImage OffscreenRenderer::Render(const Scene& scene, const ViewCamera& cam) {
  RequireDisplay();
  Populate(impl_->renderer, scene, cam);
  MMT_GL_ALLOCATIONS_NOT_LEAK_CHECKED();
  impl_->window->Render();

  return GrabWindow(impl_->window);
}

RgbImage GrabWindow(vtkRenderWindow* window) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  RgbImage out;
  out.width = dims[0];
  out.height = dims[1];
  out.pixels.resize(static_cast<size_t>(out.width) * out.height * 3);
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(img->GetPointData()->GetScalars());
  if (!scalars || scalars->GetNumberOfComponents() != 3) throw Error("VTK returned no RGB pixels");
  const unsigned char* src = scalars->GetPointer(0);
  // VTK's rows run from the bottom; ours from the top.
  const size_t row = static_cast<size_t>(out.width) * 3;
  for (int y = 0; y < out.height; ++y) {
    std::memcpy(out.pixels.data() + y * row, src + (out.height - 1 - y) * row, row);
  }
  return out;
}

void WritePng(const RgbImage& image, const std::filesystem::path& path) {
  if (image.width < 1 || image.height < 1 || image.pixels.size() != static_cast<size_t>(image.width) * image.height * 3) {
    throw Error(path.string() + ": image to write has an inconsistent size");
  }
  capture::WritePng(path, image.width, image.height, 3, image.pixels.data());
}

void RenderSnapshot(const Scene& scene, const ViewCamera& camera, int width, int height, const std::filesystem::path& png) {
  OffscreenRenderer renderer(width, height);
  WritePng(renderer.Render(scene, camera), png);
}

}  // namespace mmt::viz
